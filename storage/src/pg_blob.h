// Octree blobs in a PostgreSQL atlas, stored as rows of at most kBlobChunkBytes each, so that
// neither the server nor the client ever holds a blob as one row, and a submap of hundreds of
// megabytes is written and read a chunk at a time.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "pg_connection.h"

namespace atlas::storage::internal {

inline constexpr size_t kBlobChunkBytes = size_t{1} << 20;  // 1 MiB

// Inside a write transaction: stores `blob` of the submap version as chunks 0, 1, ...
absl::Status InsertBlobChunks(PgConnection& connection, std::string_view submap_id,
                              uint32_t version, std::string_view blob);
// Inside a read snapshot: the blob of a stored version, `byte_size` bytes long (from its submap
// row); DATA_LOSS when the chunks do not add up to it.
absl::StatusOr<std::string> SelectBlobChunks(PgConnection& connection, std::string_view submap_id,
                                             uint32_t version, uint64_t byte_size);

}  // namespace atlas::storage::internal
