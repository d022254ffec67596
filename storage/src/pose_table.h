// Row operations on the pose_sets, pose_set_poses and pose_set_suspects tables. No transaction
// of their own.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"

struct sqlite3;

namespace atlas::storage::internal {

// Inserts `set` (its pose_version is ignored and assigned) and returns the new version.
absl::StatusOr<int64_t> InsertPoseSet(sqlite3* db, const PoseSet& set, int64_t now_ms);
// Removes every set older than `keep_from_version` (their poses and suspects cascade).
absl::Status DeletePoseSetsBefore(sqlite3* db, int64_t keep_from_version);
// The newest set with its poses (by submap id) and suspects (by edge id); pose_version 0 when
// none is stored.
absl::StatusOr<PoseSet> SelectNewestPoseSet(sqlite3* db);

}  // namespace atlas::storage::internal
