// Row operations on the jobs table. No transaction of their own: AtlasDb wraps them where
// several statements must succeed together.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"

struct sqlite3;

namespace atlas::storage::internal {

// Queues a job of `kind` for the submap version (created and updated at now_ms); returns it with
// its id.
absl::StatusOr<JobRecord> InsertQueuedJob(sqlite3* db, std::string_view submap_id, uint32_t version,
                                          JobKind kind, int64_t now_ms);
// NOT_FOUND naming the id.
absl::StatusOr<JobRecord> SelectJob(sqlite3* db, uint64_t job_id);
// By job_id (= creation order); queued and running ones only when active_only.
absl::StatusOr<std::vector<JobRecord>> SelectJobs(sqlite3* db, bool active_only);
// Sets every running job back to queued (updated at now_ms); returns how many.
absl::StatusOr<uint32_t> RequeueRunningJobs(sqlite3* db, int64_t now_ms);
// NOT_FOUND naming the id.
absl::Status UpdateJobRow(sqlite3* db, uint64_t job_id, JobState state, std::string_view stage,
                          std::string_view reason, int64_t now_ms);
// Deletes the jobs of every version of the submap; returns how many.
absl::StatusOr<uint32_t> DeleteJobsOf(sqlite3* db, std::string_view submap_id);

}  // namespace atlas::storage::internal
