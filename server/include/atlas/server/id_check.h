// The one rule for the ids and names clients choose (submap ids, robot names, reference ids):
// not empty, at most kMaxIdLength bytes, and no control characters (they break terminals, DOT
// and C strings downstream). Every RPC that takes an id checks it with CheckId.
//
// Thread safety: free functions; safe to call concurrently.
#pragma once

#include <cstddef>
#include <string>

#include "absl/status/status.h"

namespace atlas::server {

inline constexpr size_t kMaxIdLength = 256;

// INVALID_ARGUMENT naming `field` (and the offending byte's position) when `id` breaks the rule.
absl::Status CheckId(const std::string& id, const char* field);

// As CheckId, but an empty id (meaning "none" or "all") is fine.
absl::Status CheckOptionalId(const std::string& id, const char* field);

}  // namespace atlas::server
