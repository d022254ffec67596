#include "pose_table.h"

#include <utility>

#include "codec.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

absl::Status InsertPoses(sqlite3* db, int64_t version, const PoseSet& set) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db,
                         "INSERT INTO pose_set_poses (pose_version, submap_id, submap_version, "
                         "component_id, transform, inputs_hash) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
                         Cat("store pose set ", version)));
  for (const OptimisedPose& pose : set.poses) {
    const std::string transform = EncodeMatrix4d(pose.T_component_submap);
    insert.BindInt64(1, version)
        .BindText(2, pose.submap_id)
        .BindInt64(3, pose.submap_version)
        .BindText(4, pose.component_id)
        .BindBlob(5, transform)
        .BindInt64(6, pose.inputs_hash);
    ATLAS_STORAGE_RETURN_IF_ERROR(insert.Run());
    insert.Reset();
  }
  return absl::OkStatus();
}

absl::Status InsertSuspects(sqlite3* db, int64_t version, const PoseSet& set) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db,
                         "INSERT INTO pose_set_suspects (pose_version, edge_id, rotation_deg_bits, "
                         "translation_m_bits) VALUES (?1, ?2, ?3, ?4)",
                         Cat("store the suspect edges of pose set ", version)));
  for (const SuspectEdge& suspect : set.suspects) {
    insert.BindInt64(1, version)
        .BindInt64(2, suspect.edge_id)
        .BindInt64(3, DoubleToBits(suspect.rotation_deg))
        .BindInt64(4, DoubleToBits(suspect.translation_m));
    ATLAS_STORAGE_RETURN_IF_ERROR(insert.Run());
    insert.Reset();
  }
  return absl::OkStatus();
}

absl::Status SelectPoses(sqlite3* db, PoseSet& set) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(
          db,
          "SELECT submap_id, submap_version, component_id, transform, inputs_hash FROM "
          "pose_set_poses WHERE pose_version = ?1 ORDER BY submap_id",
          Cat("read pose set ", set.pose_version)));
  query.BindInt64(1, set.pose_version);
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) return absl::OkStatus();
    OptimisedPose pose;
    pose.submap_id = query.ColumnText(0);
    pose.submap_version = static_cast<uint32_t>(query.ColumnInt64(1));
    pose.component_id = query.ColumnText(2);
    const std::optional<Eigen::Matrix4d> transform = DecodeMatrix4d(query.ColumnBlob(3));
    if (!transform) {
      return absl::DataLossError(Cat("storage: pose set ", set.pose_version, ": submap '",
                                     pose.submap_id, "' has a malformed transform"));
    }
    pose.T_component_submap = *transform;
    pose.inputs_hash = query.ColumnInt64(4);
    set.poses.push_back(std::move(pose));
  }
}

absl::Status SelectSuspects(sqlite3* db, PoseSet& set) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db,
                         "SELECT edge_id, rotation_deg_bits, translation_m_bits FROM "
                         "pose_set_suspects WHERE pose_version = ?1 ORDER BY edge_id",
                         Cat("read the suspect edges of pose set ", set.pose_version)));
  query.BindInt64(1, set.pose_version);
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) return absl::OkStatus();
    set.suspects.push_back({query.ColumnInt64(0), BitsToDouble(query.ColumnInt64(1)),
                            BitsToDouble(query.ColumnInt64(2))});
  }
}

}  // namespace

absl::StatusOr<int64_t> InsertPoseSet(sqlite3* db, const PoseSet& set, int64_t now_ms) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db, "INSERT INTO pose_sets (created_ms) VALUES (?1)", "store a pose set"));
  insert.BindInt64(1, set.created_unix_ms != 0 ? set.created_unix_ms : now_ms);
  ATLAS_STORAGE_RETURN_IF_ERROR(insert.Run());
  const int64_t version = insert.LastInsertRowId();
  ATLAS_STORAGE_RETURN_IF_ERROR(InsertPoses(db, version, set));
  ATLAS_STORAGE_RETURN_IF_ERROR(InsertSuspects(db, version, set));
  return version;
}

absl::Status DeletePoseSetsBefore(sqlite3* db, int64_t keep_from_version) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement erase, Statement::Prepare(db, "DELETE FROM pose_sets WHERE pose_version < ?1",
                                          Cat("remove pose sets older than ", keep_from_version)));
  erase.BindInt64(1, keep_from_version);
  return erase.Run();
}

absl::StatusOr<PoseSet> SelectNewestPoseSet(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement newest,
      Statement::Prepare(db,
                         "SELECT pose_version, created_ms FROM pose_sets ORDER BY pose_version "
                         "DESC LIMIT 1",
                         "read the newest pose set"));
  PoseSet set;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool found, newest.Step());
  if (!found) return set;
  set.pose_version = newest.ColumnInt64(0);
  set.created_unix_ms = newest.ColumnInt64(1);
  ATLAS_STORAGE_RETURN_IF_ERROR(SelectPoses(db, set));
  ATLAS_STORAGE_RETURN_IF_ERROR(SelectSuspects(db, set));
  return set;
}

}  // namespace atlas::storage::internal
