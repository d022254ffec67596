// SqliteAtlasDb: the alignment jobs.
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "clock.h"
#include "job_table.h"
#include "sqlite_atlas_db.h"
#include "status_macros.h"
#include "str_cat.h"
#include "submap_table.h"
#include "validation.h"
#include "write_checks.h"
#include "write_scope.h"

namespace atlas::storage {

using internal::Cat;
using internal::WriteScope;

absl::StatusOr<JobRecord> internal::SqliteAtlasDb::InsertJob(std::string_view submap_id,
                                                             JobKind kind) {
  const std::string what = Cat("queue job for submap '", submap_id, "'");
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateJobKind(what, kind));
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest,
                                 internal::SelectLatestVersion(db, submap_id));
  if (latest == 0) return absl::NotFoundError(Cat("storage: ", what, ": submap not found"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      JobRecord job, internal::InsertQueuedJob(db, submap_id, latest, kind, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return job;
}

absl::StatusOr<JobRecord> internal::SqliteAtlasDb::GetJob(uint64_t job_id) {
  return internal::SelectJob(handle(), job_id);
}

absl::StatusOr<std::vector<JobRecord>> internal::SqliteAtlasDb::ListJobs(bool active_only) {
  return internal::SelectJobs(handle(), active_only);
}

absl::StatusOr<std::vector<JobRecord>> internal::SqliteAtlasDb::RequeueUnfinishedJobs() {
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::RequeueRunningJobs(db, internal::NowUnixMs()).status());
  // After the requeue every active job is queued; read them in the same transaction so no
  // other connection's update slips between the two statements.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<JobRecord> queued,
                                 internal::SelectJobs(db, /*active_only=*/true));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return queued;
}

absl::Status internal::SqliteAtlasDb::UpdateJob(uint64_t job_id, JobState state,
                                                std::string_view stage, std::string_view reason) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateJobState(job_id, state));
  return internal::UpdateJobRow(handle(), job_id, state, stage, reason, internal::NowUnixMs());
}

}  // namespace atlas::storage
