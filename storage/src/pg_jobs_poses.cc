// PgAtlasDb: the alignment jobs and the optimised pose sets.
#include <optional>
#include <utility>

#include "clock.h"
#include "codec.h"
#include "pg_atlas_db.h"
#include "pg_leases.h"
#include "pg_rows.h"
#include "pg_transaction.h"
#include "record_rows.h"
#include "status_macros.h"
#include "str_cat.h"
#include "write_checks.h"

namespace atlas::storage::internal {
namespace {

absl::Status InsertPoses(PgConnection& pg, int64_t version, const PoseSet& set) {
  for (const OptimisedPose& pose : set.poses) {
    const std::string transform = EncodeMatrix4d(pose.T_component_submap);
    PgArgs args;
    args.Int(version)
        .Text(pose.submap_id)
        .Int(pose.submap_version)
        .Text(pose.component_id)
        .Bytes(transform)
        .Int(pose.inputs_hash);
    ATLAS_STORAGE_RETURN_IF_ERROR(
        pg.Exec("INSERT INTO pose_set_poses (pose_version, submap_id, submap_version, "
                "component_id, transform, inputs_hash) VALUES ($1, $2, $3, $4, $5, $6)",
                args, Cat("store pose set ", version))
            .status());
  }
  return absl::OkStatus();
}

absl::Status InsertSuspects(PgConnection& pg, int64_t version, const PoseSet& set) {
  for (const SuspectEdge& suspect : set.suspects) {
    PgArgs args;
    args.Int(version)
        .Int(suspect.edge_id)
        .Int(DoubleToBits(suspect.rotation_deg))
        .Int(DoubleToBits(suspect.translation_m));
    ATLAS_STORAGE_RETURN_IF_ERROR(
        pg.Exec("INSERT INTO pose_set_suspects (pose_version, edge_id, rotation_deg_bits, "
                "translation_m_bits) VALUES ($1, $2, $3, $4)",
                args, Cat("store the suspect edges of pose set ", version))
            .status());
  }
  return absl::OkStatus();
}

absl::Status SelectPoses(PgConnection& pg, PoseSet& set) {
  PgArgs args;
  args.Int(set.pose_version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg.Exec("SELECT submap_id, submap_version, component_id, transform, inputs_hash FROM "
              "pose_set_poses WHERE pose_version = $1 ORDER BY submap_id COLLATE \"C\"",
              args, Cat("read pose set ", set.pose_version)));
  for (int index = 0; index < rows.rows(); ++index) {
    const PgRow row = rows.Row(index);
    OptimisedPose pose;
    pose.submap_id = row.ColumnText(0);
    pose.submap_version = static_cast<uint32_t>(row.ColumnInt64(1));
    pose.component_id = row.ColumnText(2);
    const std::optional<Eigen::Matrix4d> transform = DecodeMatrix4d(row.ColumnBlob(3));
    if (!transform) {
      return absl::DataLossError(Cat("storage: pose set ", set.pose_version, ": submap '",
                                     pose.submap_id, "' has a malformed transform"));
    }
    pose.T_component_submap = *transform;
    pose.inputs_hash = row.ColumnInt64(4);
    set.poses.push_back(std::move(pose));
  }
  return absl::OkStatus();
}

absl::Status SelectSuspects(PgConnection& pg, PoseSet& set) {
  PgArgs args;
  args.Int(set.pose_version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg.Exec("SELECT edge_id, rotation_deg_bits, translation_m_bits FROM pose_set_suspects "
              "WHERE pose_version = $1 ORDER BY edge_id",
              args, Cat("read the suspect edges of pose set ", set.pose_version)));
  for (int index = 0; index < rows.rows(); ++index) {
    const PgRow row = rows.Row(index);
    set.suspects.push_back(
        {row.ColumnInt64(0), BitsToDouble(row.ColumnInt64(1)), BitsToDouble(row.ColumnInt64(2))});
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<JobRecord> PgAtlasDb::InsertJob(std::string_view submap_id, JobKind kind) {
  const std::string what = Cat("queue job for submap '", submap_id, "'");
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateJobKind(what, kind));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest, SelectPgLatestVersion(pg(), submap_id));
  if (latest == 0) return absl::NotFoundError(Cat("storage: ", what, ": submap not found"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(JobRecord job,
                                 InsertPgJob(pg(), node_, submap_id, latest, kind, NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return job;
}

absl::StatusOr<JobRecord> PgAtlasDb::GetJob(uint64_t job_id) {
  PgArgs args;
  args.Int(static_cast<int64_t>(job_id));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg().Exec("SELECT job_id, submap_id, version, state, stage, reason, "
                "created_ms, updated_ms, kind, owner_node, lease_expiry_ms FROM jobs "
                "WHERE job_id = $1",
                args, Cat("get job ", job_id)));
  if (rows.rows() == 0) return absl::NotFoundError(Cat("storage: job ", job_id, " not found"));
  return ReadJobRow(rows.Row(0));
}

absl::StatusOr<std::vector<JobRecord>> PgAtlasDb::ListJobs(bool active_only) {
  return SelectPgJobs(pg(), active_only);
}

absl::StatusOr<std::vector<JobRecord>> PgAtlasDb::RequeueUnfinishedJobs() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  PgArgs args;
  args.Int(static_cast<int>(JobState::kQueued))
      .Int(NowUnixMs())
      .Int(static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      pg().Exec("UPDATE jobs SET state = $1, updated_ms = $2 WHERE state = $3", args,
                "requeue running jobs")
          .status());
  // Read under the write lock, so no other node's update slips between the two statements.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<JobRecord> queued,
                                 SelectPgJobs(pg(), /*active_only=*/true));
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return queued;
}

absl::Status PgAtlasDb::UpdateJob(uint64_t job_id, JobState state, std::string_view stage,
                                  std::string_view reason) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateJobState(job_id, state));
  return UpdatePgJob(pg(), node_, job_id, state, stage, reason, NowUnixMs());
}

absl::StatusOr<int64_t> PgAtlasDb::StorePoseSet(const PoseSet& set) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidatePoseSet(set));
  const int64_t now_ms = NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  PgArgs created;
  created.Int(set.created_unix_ms != 0 ? set.created_unix_ms : now_ms);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult inserted,
      pg().Exec("INSERT INTO pose_sets (created_ms) VALUES ($1) RETURNING pose_version", created,
                "store a pose set"));
  const int64_t version = inserted.Row(0).ColumnInt64(0);
  ATLAS_STORAGE_RETURN_IF_ERROR(InsertPoses(pg(), version, set));
  ATLAS_STORAGE_RETURN_IF_ERROR(InsertSuspects(pg(), version, set));
  PgArgs older;
  older.Int(version);
  ATLAS_STORAGE_RETURN_IF_ERROR(pg().Exec("DELETE FROM pose_sets WHERE pose_version < $1", older,
                                          Cat("remove pose sets older than ", version))
                                    .status());
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return version;
}

absl::StatusOr<PoseSet> PgAtlasDb::NewestPoseSet() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction snapshot, PgTransaction::BeginRead(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult newest,
      pg().Exec("SELECT pose_version, created_ms FROM pose_sets ORDER BY pose_version DESC "
                "LIMIT 1",
                PgArgs(), "read the newest pose set"));
  PoseSet set;
  if (newest.rows() == 0) return set;
  set.pose_version = newest.Row(0).ColumnInt64(0);
  set.created_unix_ms = newest.Row(0).ColumnInt64(1);
  ATLAS_STORAGE_RETURN_IF_ERROR(SelectPoses(pg(), set));
  ATLAS_STORAGE_RETURN_IF_ERROR(SelectSuspects(pg(), set));
  ATLAS_STORAGE_RETURN_IF_ERROR(snapshot.Commit());
  return set;
}

}  // namespace atlas::storage::internal
