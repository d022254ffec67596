#include "job_table.h"

#include <utility>

#include "record_rows.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

constexpr int kQueued = static_cast<int>(JobState::kQueued);
constexpr int kRunning = static_cast<int>(JobState::kRunning);

}  // namespace

absl::StatusOr<JobRecord> InsertQueuedJob(sqlite3* db, std::string_view submap_id, uint32_t version,
                                          JobKind kind, int64_t now_ms) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db,
                         "INSERT INTO jobs (submap_id, version, state, stage, reason, created_ms, "
                         "updated_ms, kind) VALUES (?1, ?2, ?3, '', '', ?4, ?4, ?5)",
                         Cat("queue job for submap '", submap_id, "' v", version)));
  insert.BindText(1, submap_id)
      .BindInt64(2, version)
      .BindInt64(3, kQueued)
      .BindInt64(4, now_ms)
      .BindInt64(5, static_cast<int>(kind));
  ATLAS_STORAGE_RETURN_IF_ERROR(insert.Run());
  return QueuedJob(static_cast<uint64_t>(insert.LastInsertRowId()), submap_id, version, kind,
                   now_ms);
}

absl::StatusOr<JobRecord> SelectJob(sqlite3* db, uint64_t job_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(
          db,
          "SELECT job_id, submap_id, version, state, stage, reason, created_ms, "
          "updated_ms, kind, owner_node, lease_expiry_ms FROM jobs WHERE job_id = ?1",
          Cat("get job ", job_id)));
  query.BindInt64(1, static_cast<int64_t>(job_id));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return absl::NotFoundError(Cat("storage: job ", job_id, " not found"));
  return ReadJobRow(query);
}

absl::StatusOr<std::vector<JobRecord>> SelectJobs(sqlite3* db, bool active_only) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(
          db,
          "SELECT job_id, submap_id, version, state, stage, reason, created_ms, "
          "updated_ms, kind, owner_node, lease_expiry_ms FROM jobs WHERE ?1 = 0 OR state IN "
          "(?2, ?3) ORDER BY job_id",
          active_only ? "list active jobs" : "list jobs"));
  query.BindInt64(1, active_only ? 1 : 0).BindInt64(2, kQueued).BindInt64(3, kRunning);
  std::vector<JobRecord> jobs;
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    ATLAS_STORAGE_ASSIGN_OR_RETURN(JobRecord job, ReadJobRow(query));
    jobs.push_back(std::move(job));
  }
  return jobs;
}

absl::StatusOr<uint32_t> RequeueRunningJobs(sqlite3* db, int64_t now_ms) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement update,
      Statement::Prepare(db, "UPDATE jobs SET state = ?1, updated_ms = ?2 WHERE state = ?3",
                         "requeue running jobs"));
  update.BindInt64(1, kQueued).BindInt64(2, now_ms).BindInt64(3, kRunning);
  ATLAS_STORAGE_RETURN_IF_ERROR(update.Run());
  return static_cast<uint32_t>(update.Changes());
}

absl::Status UpdateJobRow(sqlite3* db, uint64_t job_id, JobState state, std::string_view stage,
                          std::string_view reason, int64_t now_ms) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement update,
      Statement::Prepare(db,
                         "UPDATE jobs SET state = ?2, stage = ?3, reason = ?4, updated_ms = ?5 "
                         "WHERE job_id = ?1",
                         Cat("update job ", job_id)));
  update.BindInt64(1, static_cast<int64_t>(job_id))
      .BindInt64(2, static_cast<int>(state))
      .BindText(3, stage)
      .BindText(4, reason)
      .BindInt64(5, now_ms);
  ATLAS_STORAGE_RETURN_IF_ERROR(update.Run());
  if (update.Changes() == 0) {
    return absl::NotFoundError(Cat("storage: update job ", job_id, ": job not found"));
  }
  return absl::OkStatus();
}

absl::StatusOr<uint32_t> DeleteJobsOf(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement erase, Statement::Prepare(db, "DELETE FROM jobs WHERE submap_id = ?1",
                                          Cat("delete jobs of submap '", submap_id, "'")));
  erase.BindText(1, submap_id);
  ATLAS_STORAGE_RETURN_IF_ERROR(erase.Run());
  return static_cast<uint32_t>(erase.Changes());
}

}  // namespace atlas::storage::internal
