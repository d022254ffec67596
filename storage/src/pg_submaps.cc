// PgAtlasDb: opening, submaps, deletes, anchor pins, backup and counts.
#include <optional>
#include <utility>

#include "clock.h"
#include "pg_atlas_db.h"
#include "pg_blob.h"
#include "pg_rows.h"
#include "pg_schema.h"
#include "pg_transaction.h"
#include "record_rows.h"
#include "status_macros.h"
#include "str_cat.h"
#include "validation.h"
#include "write_checks.h"

namespace atlas::storage::internal {
namespace {

absl::StatusOr<std::optional<std::string>> SelectOwner(PgConnection& pg,
                                                       std::string_view submap_id) {
  PgArgs args;
  args.Text(submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult owner, pg.Exec("SELECT robot_id FROM submaps WHERE submap_id = $1 LIMIT 1", args,
                              Cat("find owner of submap '", submap_id, "'")));
  if (owner.rows() == 0) return std::optional<std::string>();
  return std::optional<std::string>(owner.Row(0).ColumnText(0));
}

absl::Status InsertSubmapRow(PgConnection& pg, const SubmapRecord& submap) {
  const std::string hint_transform = EncodeMatrix4d(submap.hint_transform);
  PgArgs args;
  args.Text(submap.submap_id)
      .Int(submap.version)
      .Text(submap.robot_id)
      .Int(static_cast<int>(submap.format))
      .Double(submap.resolution)
      .Int(static_cast<int64_t>(submap.node_count))
      .Int(static_cast<int64_t>(submap.byte_size))
      .Double(submap.bounding_box.min.x())
      .Double(submap.bounding_box.min.y())
      .Double(submap.bounding_box.min.z())
      .Double(submap.bounding_box.max.x())
      .Double(submap.bounding_box.max.y())
      .Double(submap.bounding_box.max.z())
      .Int(submap.uploaded_unix_ms)
      .Int(static_cast<int>(submap.hint_kind))
      .Text(submap.hint_reference_id)
      .Bytes(hint_transform);
  return pg
      .Exec(
          "INSERT INTO submaps (submap_id, version, robot_id, format, resolution, "
          "node_count, byte_size, bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, "
          "bbox_max_y, bbox_max_z, uploaded_ms, hint_kind, hint_reference_id, "
          "hint_transform) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, "
          "$13, $14, $15, $16, $17)",
          args, Cat("insert submap '", submap.submap_id, "' v", submap.version))
      .status();
}

// Registers the robot, takes the next version number of the id (deleted versions count) and
// remembers it as the id's last.
absl::StatusOr<uint32_t> TakeNextVersion(PgConnection& pg, const SubmapRecord& submap) {
  PgArgs robot;
  robot.Text(submap.robot_id).Int(submap.uploaded_unix_ms);
  ATLAS_STORAGE_RETURN_IF_ERROR(pg.Exec("INSERT INTO robots (robot_id, first_seen_ms) VALUES "
                                        "($1, $2) ON CONFLICT (robot_id) DO NOTHING",
                                        robot, Cat("register robot '", submap.robot_id, "'"))
                                    .status());
  PgArgs id;
  id.Text(submap.submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult next,
      pg.Exec("INSERT INTO submap_last_versions (submap_id, last_version) VALUES ($1, 1) "
              "ON CONFLICT (submap_id) DO UPDATE SET "
              "last_version = submap_last_versions.last_version + 1 RETURNING last_version",
              id, Cat("next version of submap '", submap.submap_id, "'")));
  return static_cast<uint32_t>(next.Row(0).ColumnInt64(0));
}

absl::StatusOr<uint32_t> DeleteRowsOf(PgConnection& pg, const char* sql, std::string_view what,
                                      std::string_view submap_id) {
  PgArgs args;
  args.Text(submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgResult deleted,
                                 pg.Exec(sql, args, Cat(what, " of submap '", submap_id, "'")));
  return static_cast<uint32_t>(deleted.Changes());
}

}  // namespace

absl::StatusOr<std::unique_ptr<AtlasDb>> PgAtlasDb::Open(const Params& params) {
  PgConnection::Params connection_params;
  connection_params.url = params.path;
  connection_params.lock_timeout_ms = params.busy_timeout_ms;
  connection_params.serving = params.serving;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::unique_ptr<PgConnection> connection,
                                 PgConnection::Open(connection_params));
  ATLAS_STORAGE_RETURN_IF_ERROR(MigratePgSchema(*connection));
  return std::unique_ptr<AtlasDb>(
      new PgAtlasDb(std::move(connection), PgNode{params.node_id, params.job_lease_ms}));
}

int PgAtlasDb::SchemaVersion() const {
  const absl::StatusOr<int> version = ReadPgSchemaVersion(pg());
  return version.ok() ? *version : -1;
}

absl::StatusOr<AtlasDb::Inserted> PgAtlasDb::InsertSubmapVersion(const SubmapRecord& submap,
                                                                 std::string_view blob,
                                                                 bool queue_job) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateSubmap(submap));
  const int64_t now_ms = NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const std::optional<std::string> owner,
                                 SelectOwner(pg(), submap.submap_id));
  if (owner && *owner != submap.robot_id) return ForeignSubmapError(submap, *owner);
  Inserted inserted;
  inserted.submap = submap;
  inserted.submap.byte_size = blob.size();
  if (inserted.submap.uploaded_unix_ms == 0) inserted.submap.uploaded_unix_ms = now_ms;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(inserted.submap.version, TakeNextVersion(pg(), inserted.submap));
  ATLAS_STORAGE_RETURN_IF_ERROR(InsertSubmapRow(pg(), inserted.submap));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      InsertBlobChunks(pg(), submap.submap_id, inserted.submap.version, blob));
  if (queue_job) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        inserted.job, InsertPgJob(pg(), node_, submap.submap_id, inserted.submap.version,
                                  JobKind::kUpload, now_ms));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return inserted;
}

absl::StatusOr<SubmapRecord> PgAtlasDb::GetSubmap(std::string_view submap_id, uint32_t version) {
  return SelectPgSubmap(pg(), submap_id, version);
}

absl::StatusOr<std::string> PgAtlasDb::GetSubmapBlob(std::string_view submap_id, uint32_t version) {
  // The row and its chunks from one snapshot: a concurrent delete cannot leave half a blob.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction snapshot, PgTransaction::BeginRead(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const SubmapRecord submap,
                                 SelectPgSubmap(pg(), submap_id, version));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      std::string blob, SelectBlobChunks(pg(), submap_id, submap.version, submap.byte_size));
  ATLAS_STORAGE_RETURN_IF_ERROR(snapshot.Commit());
  return blob;
}

absl::StatusOr<uint64_t> PgAtlasDb::StoredBlobBytes() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult sum, pg().Exec("SELECT COALESCE(SUM(byte_size), 0) FROM submaps", PgArgs(),
                              "sum the stored blob bytes"));
  return static_cast<uint64_t>(sum.Row(0).ColumnInt64(0));
}

absl::StatusOr<std::vector<SubmapRecord>> PgAtlasDb::ListLatestSubmaps(std::string_view robot_id) {
  PgArgs args;
  args.Text(robot_id);
  // insert_order breaks ties in upload time by insertion order (uploads within one millisecond).
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg().Exec(
          "SELECT s.submap_id, s.version, s.robot_id, s.format, s.resolution, s.node_count, "
          "s.byte_size, s.bbox_min_x, s.bbox_min_y, s.bbox_min_z, s.bbox_max_x, s.bbox_max_y, "
          "s.bbox_max_z, s.uploaded_ms, s.hint_kind, s.hint_reference_id, s.hint_transform "
          "FROM submaps AS s JOIN ("
          "  SELECT submap_id, MAX(version) AS latest, MIN(uploaded_ms) AS first_ms, "
          "         MIN(insert_order) AS first_row "
          "  FROM submaps WHERE $1::text = '' OR robot_id = $1::text GROUP BY submap_id"
          ") AS g ON s.submap_id = g.submap_id AND s.version = g.latest "
          "ORDER BY g.first_ms, g.first_row",
          args,
          robot_id.empty() ? std::string("list submaps")
                           : Cat("list submaps of robot '", robot_id, "'")));
  std::vector<SubmapRecord> submaps;
  submaps.reserve(static_cast<size_t>(rows.rows()));
  for (int row = 0; row < rows.rows(); ++row) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(SubmapRecord submap, ReadSubmapRow(rows.Row(row)));
    submaps.push_back(std::move(submap));
  }
  return submaps;
}

absl::StatusOr<AtlasDb::Deleted> PgAtlasDb::DeleteSubmap(
    std::string_view submap_id, const std::function<absl::Status(AtlasDb&)>& relink) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t stored, SelectPgLatestVersion(pg(), submap_id));
  if (stored == 0) return SubmapIdNotFound("delete submap", submap_id);
  Deleted deleted;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(deleted.edges, DeletePgEdgesTouching(pg(), submap_id, ""));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      DeleteRowsOf(pg(), "DELETE FROM jobs WHERE submap_id = $1", "delete jobs", submap_id)
          .status());
  ATLAS_STORAGE_RETURN_IF_ERROR(
      DeleteRowsOf(pg(), "DELETE FROM anchor_pins WHERE submap_id = $1", "unpin anchor", submap_id)
          .status());
  ATLAS_STORAGE_RETURN_IF_ERROR(DeleteRowsOf(pg(),
                                             "DELETE FROM submap_blob_chunks WHERE submap_id = $1",
                                             "delete blobs", submap_id)
                                    .status());
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      deleted.versions,
      DeleteRowsOf(pg(), "DELETE FROM submaps WHERE submap_id = $1", "delete versions", submap_id));
  if (relink) {
    // Its calls on *this nest inside `transaction`; an error here undoes the delete too.
    const absl::Status relinked = relink(*this);
    if (!relinked.ok()) {
      return absl::Status(relinked.code(), Cat("storage: delete submap '", submap_id,
                                               "': relink: ", relinked.message()));
    }
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return deleted;
}

absl::Status PgAtlasDb::PinAnchor(std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t stored, SelectPgLatestVersion(pg(), submap_id));
  if (stored == 0) return SubmapIdNotFound("pin anchor", submap_id);
  // Delete and insert rather than update, so the pin takes a new pin_id: "latest pin" is the
  // order of the pins even when the wall clock stepped back.
  ATLAS_STORAGE_RETURN_IF_ERROR(
      DeleteRowsOf(pg(), "DELETE FROM anchor_pins WHERE submap_id = $1", "unpin anchor", submap_id)
          .status());
  PgArgs args;
  args.Text(submap_id).Int(NowUnixMs());
  ATLAS_STORAGE_RETURN_IF_ERROR(
      pg().Exec("INSERT INTO anchor_pins (submap_id, pinned_ms) VALUES ($1, $2)", args,
                Cat("pin anchor '", submap_id, "'"))
          .status());
  return transaction.Commit();
}

absl::StatusOr<std::vector<AtlasDb::AnchorPin>> PgAtlasDb::ListAnchorPins() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows, pg().Exec("SELECT submap_id, pinned_ms FROM anchor_pins ORDER BY pin_id",
                               PgArgs(), "list anchor pins"));
  std::vector<AnchorPin> pins;
  for (int row = 0; row < rows.rows(); ++row) {
    pins.push_back({rows.Row(row).ColumnText(0), rows.Row(row).ColumnInt64(1)});
  }
  return pins;
}

absl::StatusOr<AtlasDb::BackupReport> PgAtlasDb::Backup(const std::string& /*dest_path*/,
                                                        const BackupParams& /*params*/,
                                                        const BackupStop& /*stop*/) {
  return absl::FailedPreconditionError(
      "storage: backup: a PostgreSQL atlas is backed up with PostgreSQL's own tools (pg_dump, "
      "pg_basebackup), not by atlasd");
}

absl::StatusOr<AtlasDb::Counts> PgAtlasDb::CountAll() {
  PgArgs args;
  args.Int(static_cast<int>(JobState::kQueued)).Int(static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult counted, pg().Exec("SELECT (SELECT COUNT(*) FROM robots), "
                                  "(SELECT COUNT(DISTINCT submap_id) FROM submaps), "
                                  "(SELECT COUNT(*) FROM submaps), (SELECT COUNT(*) FROM edges), "
                                  "(SELECT COUNT(*) FROM jobs WHERE state = $1::integer), "
                                  "(SELECT COUNT(*) FROM jobs WHERE state = $2::integer)",
                                  args, "count rows"));
  return ReadCounts(counted.Row(0));
}

}  // namespace atlas::storage::internal
