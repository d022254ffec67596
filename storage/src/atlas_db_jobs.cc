// AtlasDb: the alignment jobs.
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "atlas_db_impl.h"
#include "clock.h"
#include "job_table.h"
#include "status_macros.h"
#include "str_cat.h"
#include "submap_table.h"
#include "validation.h"
#include "write_scope.h"

namespace atlas::storage {

using internal::Cat;
using internal::WriteScope;

absl::StatusOr<JobRecord> AtlasDb::InsertJob(std::string_view submap_id, JobKind kind) {
  const std::string what = Cat("queue job for submap '", submap_id, "'");
  if (!internal::IsKnownJobKind(kind)) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": unknown kind ", static_cast<int>(kind)));
  }
  sqlite3* db = impl_->db();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest,
                                 internal::SelectLatestVersion(db, submap_id));
  if (latest == 0) return absl::NotFoundError(Cat("storage: ", what, ": submap not found"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      JobRecord job, internal::InsertQueuedJob(db, submap_id, latest, kind, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return job;
}

absl::StatusOr<JobRecord> AtlasDb::GetJob(uint64_t job_id) {
  return internal::SelectJob(impl_->db(), job_id);
}

absl::StatusOr<std::vector<JobRecord>> AtlasDb::ListJobs(bool active_only) {
  return internal::SelectJobs(impl_->db(), active_only);
}

absl::StatusOr<std::vector<JobRecord>> AtlasDb::RequeueUnfinishedJobs() {
  sqlite3* db = impl_->db();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::RequeueRunningJobs(db, internal::NowUnixMs()).status());
  // After the requeue every active job is queued; read them in the same transaction so no
  // other connection's update slips between the two statements.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<JobRecord> queued,
                                 internal::SelectJobs(db, /*active_only=*/true));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return queued;
}

absl::Status AtlasDb::UpdateJob(uint64_t job_id, JobState state, std::string_view stage,
                                std::string_view reason) {
  if (!internal::IsKnownJobState(state)) {
    return absl::InvalidArgumentError(
        Cat("storage: update job ", job_id, ": unknown state ", static_cast<int>(state)));
  }
  return internal::UpdateJobRow(impl_->db(), job_id, state, stage, reason, internal::NowUnixMs());
}

}  // namespace atlas::storage
