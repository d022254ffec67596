// The absl::Status codes of PostgreSQL's errors, chosen as the SQLite backend chooses them for
// the same failure (a unique key taken, a lock not granted, a full disk, ...), so that the
// server's one mapping to gRPC codes holds for both backends.
//
// Thread safety: stateless functions; safe from any thread.
#pragma once

#include <string_view>

#include "absl/status/status.h"

namespace atlas::storage::internal {

// The code for a five-character SQLSTATE ("" when the client library failed before the
// server answered: the connection is gone, UNAVAILABLE).
absl::StatusCode StatusCodeForSqlState(std::string_view sqlstate);

}  // namespace atlas::storage::internal
