#include "submap_table.h"

#include <utility>

#include "codec.h"
#include "record_rows.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"
#include "write_checks.h"

namespace atlas::storage::internal {
namespace {

// The column list every submap SELECT below starts with, in this order (ReadSubmapRow reads
// them by position). Repeated literally in each query rather than pasted together at run time.
//   submap_id, version, robot_id, format, resolution, node_count, byte_size,
//   bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z,
//   uploaded_ms, hint_kind, hint_reference_id, hint_transform

absl::StatusOr<std::vector<SubmapRecord>> ReadSubmapRows(Statement& query) {
  std::vector<SubmapRecord> submaps;
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    ATLAS_STORAGE_ASSIGN_OR_RETURN(SubmapRecord submap, ReadSubmapRow(query));
    submaps.push_back(std::move(submap));
  }
  return submaps;
}

}  // namespace

absl::Status InsertRobotIfNew(sqlite3* db, std::string_view robot_id, int64_t first_seen_ms) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db,
                         "INSERT INTO robots (robot_id, first_seen_ms) VALUES (?1, ?2) "
                         "ON CONFLICT (robot_id) DO NOTHING",
                         Cat("register robot '", robot_id, "'")));
  insert.BindText(1, robot_id).BindInt64(2, first_seen_ms);
  return insert.Run();
}

absl::StatusOr<std::optional<std::string>> SelectSubmapOwner(sqlite3* db,
                                                             std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT robot_id FROM submaps WHERE submap_id = ?1 LIMIT 1",
                         Cat("find owner of submap '", submap_id, "'")));
  query.BindText(1, submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return std::optional<std::string>();
  return std::optional<std::string>(query.ColumnText(0));
}

absl::StatusOr<uint32_t> CountSubmapVersions(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query, Statement::Prepare(db, "SELECT COUNT(*) FROM submaps WHERE submap_id = ?1",
                                          Cat("count versions of submap '", submap_id, "'")));
  query.BindText(1, submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  return row ? static_cast<uint32_t>(query.ColumnInt64(0)) : 0u;
}

absl::StatusOr<uint32_t> SelectLatestVersion(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT COALESCE(MAX(version), 0) FROM submaps WHERE submap_id = ?1",
                         Cat("latest version of submap '", submap_id, "'")));
  query.BindText(1, submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  return row ? static_cast<uint32_t>(query.ColumnInt64(0)) : 0u;
}

absl::StatusOr<bool> SubmapVersionExists(sqlite3* db, std::string_view submap_id,
                                         uint32_t version) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT 1 FROM submaps WHERE submap_id = ?1 AND version = ?2",
                         Cat("find submap '", submap_id, "' v", version)));
  query.BindText(1, submap_id).BindInt64(2, version);
  return query.Step();
}

absl::StatusOr<uint32_t> SelectNextVersion(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db,
                         "SELECT COALESCE(MAX(last_version), 0) + 1 FROM submap_last_versions "
                         "WHERE submap_id = ?1",
                         Cat("next version of submap '", submap_id, "'")));
  query.BindText(1, submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return absl::InternalError("storage: next version: no answer");
  return static_cast<uint32_t>(query.ColumnInt64(0));
}

absl::Status RecordLastVersion(sqlite3* db, std::string_view submap_id, uint32_t version) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement upsert,
      Statement::Prepare(db,
                         "INSERT INTO submap_last_versions (submap_id, last_version) "
                         "VALUES (?1, ?2) ON CONFLICT (submap_id) DO UPDATE SET "
                         "last_version = MAX(last_version, excluded.last_version)",
                         Cat("record version ", version, " of submap '", submap_id, "'")));
  upsert.BindText(1, submap_id).BindInt64(2, version);
  return upsert.Run();
}

absl::Status InsertSubmapRow(sqlite3* db, const SubmapRecord& submap) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(
          db,
          "INSERT INTO submaps (submap_id, version, robot_id, format, resolution, node_count, "
          "byte_size, bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z, "
          "uploaded_ms, hint_kind, hint_reference_id, hint_transform) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)",
          Cat("insert submap '", submap.submap_id, "' v", submap.version)));
  const std::string hint_transform = EncodeMatrix4d(submap.hint_transform);
  insert.BindText(1, submap.submap_id)
      .BindInt64(2, submap.version)
      .BindText(3, submap.robot_id)
      .BindInt64(4, static_cast<int>(submap.format))
      .BindDouble(5, submap.resolution)
      .BindInt64(6, static_cast<int64_t>(submap.node_count))
      .BindInt64(7, static_cast<int64_t>(submap.byte_size))
      .BindDouble(8, submap.bounding_box.min.x())
      .BindDouble(9, submap.bounding_box.min.y())
      .BindDouble(10, submap.bounding_box.min.z())
      .BindDouble(11, submap.bounding_box.max.x())
      .BindDouble(12, submap.bounding_box.max.y())
      .BindDouble(13, submap.bounding_box.max.z())
      .BindInt64(14, submap.uploaded_unix_ms)
      .BindInt64(15, static_cast<int>(submap.hint_kind))
      .BindText(16, submap.hint_reference_id)
      .BindBlob(17, hint_transform);
  return insert.Run();
}

absl::Status InsertBlobRow(sqlite3* db, std::string_view submap_id, uint32_t version,
                           std::string_view blob) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(
          db, "INSERT INTO submap_blobs (submap_id, version, blob) VALUES (?1, ?2, ?3)",
          Cat("insert blob of submap '", submap_id, "' v", version, " (", blob.size(), " bytes)")));
  insert.BindText(1, submap_id).BindInt64(2, version).BindBlob(3, blob);
  return insert.Run();
}

absl::StatusOr<uint64_t> SumBlobBytes(sqlite3* db) {
  // length() of a BLOB reads the record header only, not the blob's pages.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT COALESCE(SUM(length(blob)), 0) FROM submap_blobs",
                         "sum the stored blob bytes"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return absl::InternalError("storage: sum the stored blob bytes: no answer");
  return static_cast<uint64_t>(query.ColumnInt64(0));
}

// The columns ReadSubmapRow() reads, in its order.
constexpr const char* kSelectSubmapColumns =
    "SELECT submap_id, version, robot_id, format, resolution, node_count, byte_size, "
    "bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z, "
    "uploaded_ms, hint_kind, hint_reference_id, hint_transform ";

absl::StatusOr<SubmapRecord> SelectSubmap(sqlite3* db, std::string_view submap_id,
                                          uint32_t version) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db,
                         std::string(kSelectSubmapColumns) +
                             "FROM submaps WHERE submap_id = ?1 AND (?2 = 0 OR version = ?2) "
                             "ORDER BY version DESC LIMIT 1",
                         Cat("get submap '", submap_id, "'")));
  query.BindText(1, submap_id).BindInt64(2, version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return SubmapVersionNotFound(submap_id, version);
  return ReadSubmapRow(query);
}

absl::StatusOr<std::string> SelectSubmapBlob(sqlite3* db, std::string_view submap_id,
                                             uint32_t version) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query, Statement::Prepare(db,
                                          "SELECT blob FROM submap_blobs "
                                          "WHERE submap_id = ?1 AND (?2 = 0 OR version = ?2) "
                                          "ORDER BY version DESC LIMIT 1",
                                          Cat("get blob of submap '", submap_id, "'")));
  query.BindText(1, submap_id).BindInt64(2, version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return SubmapVersionNotFound(submap_id, version);
  return query.ColumnBlob(0);
}

absl::StatusOr<std::vector<SubmapRecord>> SelectLatestSubmaps(sqlite3* db,
                                                              std::string_view robot_id) {
  // rowid breaks ties in upload time by insertion order (uploads within one millisecond).
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(
          db,
          "SELECT s.submap_id, s.version, s.robot_id, s.format, s.resolution, s.node_count, "
          "s.byte_size, s.bbox_min_x, s.bbox_min_y, s.bbox_min_z, s.bbox_max_x, s.bbox_max_y, "
          "s.bbox_max_z, s.uploaded_ms, s.hint_kind, s.hint_reference_id, s.hint_transform "
          "FROM submaps AS s JOIN ("
          "  SELECT submap_id, MAX(version) AS latest, MIN(uploaded_ms) AS first_ms, "
          "         MIN(rowid) AS first_row "
          "  FROM submaps WHERE ?1 = '' OR robot_id = ?1 GROUP BY submap_id"
          ") AS g ON s.submap_id = g.submap_id AND s.version = g.latest "
          "ORDER BY g.first_ms, g.first_row",
          robot_id.empty() ? std::string("list submaps")
                           : Cat("list submaps of robot '", robot_id, "'")));
  query.BindText(1, robot_id);
  return ReadSubmapRows(query);
}

absl::StatusOr<uint32_t> DeleteSubmapRows(sqlite3* db, std::string_view submap_id) {
  {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        Statement blobs, Statement::Prepare(db, "DELETE FROM submap_blobs WHERE submap_id = ?1",
                                            Cat("delete blobs of submap '", submap_id, "'")));
    blobs.BindText(1, submap_id);
    ATLAS_STORAGE_RETURN_IF_ERROR(blobs.Run());
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement versions, Statement::Prepare(db, "DELETE FROM submaps WHERE submap_id = ?1",
                                             Cat("delete versions of submap '", submap_id, "'")));
  versions.BindText(1, submap_id);
  ATLAS_STORAGE_RETURN_IF_ERROR(versions.Run());
  return static_cast<uint32_t>(versions.Changes());
}

}  // namespace atlas::storage::internal
