// Row operations on the robots, submaps, submap_blobs and submap_last_versions tables. They run no
// transaction of their own: AtlasDb composes them inside one when several must succeed together.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"

struct sqlite3;

namespace atlas::storage::internal {

// Adds the robot unless it is known (its first_seen_ms then stays).
absl::Status InsertRobotIfNew(sqlite3* db, std::string_view robot_id, int64_t first_seen_ms);

// The robot that owns `submap_id`, or nullopt for an unknown submap.
absl::StatusOr<std::optional<std::string>> SelectSubmapOwner(sqlite3* db,
                                                             std::string_view submap_id);
// Number of stored versions of `submap_id` (0 when unknown).
absl::StatusOr<uint32_t> CountSubmapVersions(sqlite3* db, std::string_view submap_id);
// The latest stored version of `submap_id` (0 when unknown).
absl::StatusOr<uint32_t> SelectLatestVersion(sqlite3* db, std::string_view submap_id);
// True when that version of the submap is stored.
absl::StatusOr<bool> SubmapVersionExists(sqlite3* db, std::string_view submap_id, uint32_t version);
// The highest version the id ever had + 1, deleted versions included (1 for a new submap id).
absl::StatusOr<uint32_t> SelectNextVersion(sqlite3* db, std::string_view submap_id);
// Records `version` as the highest the id ever had, unless a higher one is recorded.
absl::Status RecordLastVersion(sqlite3* db, std::string_view submap_id, uint32_t version);

// Inserts the row as given (version and byte_size included) and its blob.
absl::Status InsertSubmapRow(sqlite3* db, const SubmapRecord& submap);
absl::Status InsertBlobRow(sqlite3* db, std::string_view submap_id, uint32_t version,
                           std::string_view blob);

// Bytes of every stored blob, older versions included.
absl::StatusOr<uint64_t> SumBlobBytes(sqlite3* db);

// version 0 = latest. NOT_FOUND naming the id (and the version when one was asked for).
absl::StatusOr<SubmapRecord> SelectSubmap(sqlite3* db, std::string_view submap_id,
                                          uint32_t version);
absl::StatusOr<std::string> SelectSubmapBlob(sqlite3* db, std::string_view submap_id,
                                             uint32_t version);
// Latest version of every submap (of one robot when robot_id is not empty), ordered by the
// upload time of each submap's first stored version, then by insertion order.
absl::StatusOr<std::vector<SubmapRecord>> SelectLatestSubmaps(sqlite3* db,
                                                              std::string_view robot_id);
// Deletes every version and blob of the submap; returns the number of versions deleted. Rows
// that reference them (jobs) must be gone first: the foreign keys refuse otherwise. The last
// version number stays recorded.
absl::StatusOr<uint32_t> DeleteSubmapRows(sqlite3* db, std::string_view submap_id);

}  // namespace atlas::storage::internal
