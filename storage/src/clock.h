// The wall clock as the database stores it.
//
// Thread safety: stateless; safe from any thread.
#pragma once

#include <chrono>
#include <cstdint>

namespace atlas::storage::internal {

// Milliseconds since the Unix epoch (the unit of every *_ms column).
inline int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace atlas::storage::internal
