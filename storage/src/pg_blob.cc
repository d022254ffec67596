#include "pg_blob.h"

#include <algorithm>

#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {

absl::Status InsertBlobChunks(PgConnection& connection, std::string_view submap_id,
                              uint32_t version, std::string_view blob) {
  const std::string what =
      Cat("insert blob of submap '", submap_id, "' v", version, " (", blob.size(), " bytes)");
  for (size_t offset = 0, index = 0; offset < blob.size(); offset += kBlobChunkBytes, ++index) {
    PgArgs args;
    args.Text(submap_id)
        .Int(version)
        .Int(static_cast<int64_t>(index))
        .Bytes(blob.substr(offset, kBlobChunkBytes));
    ATLAS_STORAGE_RETURN_IF_ERROR(connection
                                      .Exec("INSERT INTO submap_blob_chunks (submap_id, version, "
                                            "chunk_index, bytes) VALUES ($1, $2, $3, $4)",
                                            args, what)
                                      .status());
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> SelectBlobChunks(PgConnection& connection, std::string_view submap_id,
                                             uint32_t version, uint64_t byte_size) {
  const std::string what = Cat("get blob of submap '", submap_id, "' v", version);
  std::string blob;
  blob.reserve(byte_size);
  for (int64_t index = 0; blob.size() < byte_size; ++index) {
    PgArgs args;
    args.Text(submap_id).Int(version).Int(index);
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        PgResult chunk,
        connection.Exec("SELECT bytes FROM submap_blob_chunks "
                        "WHERE submap_id = $1 AND version = $2 AND chunk_index = $3",
                        args, what, /*binary_result=*/true));
    if (chunk.rows() != 1) {
      return absl::DataLossError(Cat("storage: ", what, ": chunk ", index, " is missing after ",
                                     blob.size(), " of ", byte_size, " bytes"));
    }
    const std::string bytes = chunk.Row(0).ColumnBlob(0);
    if (bytes.empty() || blob.size() + bytes.size() > byte_size) {
      return absl::DataLossError(Cat("storage: ", what, ": chunk ", index, " holds ", bytes.size(),
                                     " bytes, more than the ", byte_size - blob.size(),
                                     " left or none"));
    }
    blob += bytes;
  }
  return blob;
}

}  // namespace atlas::storage::internal
