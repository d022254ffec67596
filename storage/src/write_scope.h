// The unit every AtlasDb write runs in (RAII): a Transaction (BEGIN IMMEDIATE) when none is
// open on the connection, else a Savepoint inside the open one. So an AtlasDb call made from
// inside another (e.g. from DeleteSubmap's relink callback) nests: its error undoes only its own
// writes, and the outer call decides whether everything commits together.
//
// Thread safety: NOT thread-safe, like the connection it runs on.
#pragma once

#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "savepoint.h"
#include "transaction.h"

struct sqlite3;

namespace atlas::storage::internal {

class WriteScope {
 public:
  static absl::StatusOr<WriteScope> Begin(sqlite3* db);

  // Commits the transaction, or releases the savepoint into the enclosing transaction.
  absl::Status Commit();

 private:
  WriteScope() = default;

  std::optional<Transaction> transaction_;  // the outermost level
  std::optional<Savepoint> savepoint_;      // a nested level
};

}  // namespace atlas::storage::internal
