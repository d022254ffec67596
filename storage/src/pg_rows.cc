#include "pg_rows.h"

#include <utility>

#include "record_rows.h"
#include "status_macros.h"
#include "str_cat.h"
#include "write_checks.h"

namespace atlas::storage::internal {

absl::StatusOr<SubmapRecord> SelectPgSubmap(PgConnection& pg, std::string_view submap_id,
                                            uint32_t version) {
  PgArgs args;
  args.Text(submap_id).Int(version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg.Exec("SELECT submap_id, version, robot_id, format, resolution, node_count, byte_size, "
              "bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z, "
              "uploaded_ms, hint_kind, hint_reference_id, hint_transform FROM submaps "
              "WHERE submap_id = $1 AND ($2::integer = 0 OR version = $2::integer) "
              "ORDER BY version DESC LIMIT 1",
              args, Cat("get submap '", submap_id, "'")));
  if (rows.rows() == 0) return SubmapVersionNotFound(submap_id, version);
  return ReadSubmapRow(rows.Row(0));
}

absl::StatusOr<uint32_t> SelectPgLatestVersion(PgConnection& pg, std::string_view submap_id) {
  PgArgs args;
  args.Text(submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult latest, pg.Exec("SELECT COALESCE(MAX(version), 0) FROM submaps WHERE submap_id = $1",
                               args, Cat("latest version of submap '", submap_id, "'")));
  return static_cast<uint32_t>(latest.Row(0).ColumnInt64(0));
}

absl::StatusOr<uint32_t> DeletePgEdgesTouching(PgConnection& pg, std::string_view submap_id,
                                               std::string_view method_prefix) {
  // starts_with rather than LIKE: LIKE treats '%' and '_' in the prefix as wildcards. Scores
  // go with their edge (ON DELETE CASCADE).
  PgArgs args;
  args.Text(submap_id).Text(method_prefix);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult deleted,
      pg.Exec("DELETE FROM edges WHERE (from_submap_id = $1 OR to_submap_id = $1) "
              "AND starts_with(method, $2::text)",
              args,
              Cat("delete edges of submap '", submap_id, "' with method '", method_prefix, "*'")));
  return static_cast<uint32_t>(deleted.Changes());
}

absl::StatusOr<JobRecord> InsertPgJob(PgConnection& pg, const PgNode& node,
                                      std::string_view submap_id, uint32_t version, JobKind kind,
                                      int64_t now_ms) {
  const int64_t expiry_ms = node.id.empty() ? 0 : now_ms + node.lease_ms;
  PgArgs args;
  args.Text(submap_id)
      .Int(version)
      .Int(static_cast<int>(JobState::kQueued))
      .Int(now_ms)
      .Int(static_cast<int>(kind))
      .Text(node.id)
      .Int(expiry_ms);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult inserted,
      pg.Exec("INSERT INTO jobs (submap_id, version, state, stage, reason, created_ms, "
              "updated_ms, kind, owner_node, lease_expiry_ms) VALUES ($1, $2, $3, '', '', $4, "
              "$4, $5, $6, $7) RETURNING job_id",
              args, Cat("queue job for submap '", submap_id, "' v", version)));
  JobRecord job = QueuedJob(static_cast<uint64_t>(inserted.Row(0).ColumnInt64(0)), submap_id,
                            version, kind, now_ms);
  job.owner_node = node.id;
  job.lease_expiry_unix_ms = expiry_ms;
  return job;
}

absl::StatusOr<std::vector<JobRecord>> SelectPgJobs(PgConnection& pg, bool active_only) {
  PgArgs args;
  args.Int(active_only ? 1 : 0)
      .Int(static_cast<int>(JobState::kQueued))
      .Int(static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg.Exec("SELECT job_id, submap_id, version, state, stage, reason, created_ms, "
              "updated_ms, kind, owner_node, lease_expiry_ms FROM jobs WHERE $1::integer = 0 OR "
              "state IN ($2::integer, "
              "$3::integer) ORDER BY job_id",
              args, active_only ? "list active jobs" : "list jobs"));
  std::vector<JobRecord> jobs;
  jobs.reserve(static_cast<size_t>(rows.rows()));
  for (int row = 0; row < rows.rows(); ++row) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(JobRecord job, ReadJobRow(rows.Row(row)));
    jobs.push_back(std::move(job));
  }
  return jobs;
}

}  // namespace atlas::storage::internal
