// SqliteAtlasDb: opening, submaps, deletes, anchor pins, backup and counts. Edges are in
// atlas_db_edges.cc, jobs in atlas_db_jobs.cc.
#include "atlas/storage/atlas_db.h"

#include <utility>

#include "anchor_table.h"
#include "backup.h"
#include "clock.h"
#include "connection.h"
#include "edge_table.h"
#include "job_table.h"
#include "pragmas.h"
#include "record_rows.h"
#include "schema.h"
#include "sqlite_atlas_db.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"
#include "submap_table.h"
#include "validation.h"
#include "write_checks.h"
#include "write_scope.h"

namespace atlas::storage {

using internal::Statement;
using internal::WriteScope;

absl::StatusOr<std::unique_ptr<AtlasDb>> internal::SqliteAtlasDb::Open(const Params& params) {
  if (!params.node_id.empty()) {
    return absl::InvalidArgumentError(
        "storage: an SQLite atlas is served by one atlasd; node ids and job leases need a "
        "PostgreSQL atlas");
  }
  internal::Connection::Params connection_params;
  connection_params.path = params.path;
  connection_params.busy_timeout_ms = params.busy_timeout_ms;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::unique_ptr<internal::Connection> connection,
                                 internal::Connection::Open(connection_params));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ApplyConnectionPragmas(*connection));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::MigrateSchema(connection->handle()));
  return std::unique_ptr<AtlasDb>(new SqliteAtlasDb(std::move(connection)));
}

int internal::SqliteAtlasDb::SchemaVersion() const {
  const absl::StatusOr<int> version = internal::ReadSchemaVersion(handle());
  return version.ok() ? *version : -1;
}

absl::StatusOr<AtlasDb::Inserted> internal::SqliteAtlasDb::InsertSubmapVersion(
    const SubmapRecord& submap, std::string_view blob, bool queue_job) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateSubmap(submap));
  sqlite3* db = handle();
  const int64_t now_ms = internal::NowUnixMs();

  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const std::optional<std::string> owner,
                                 internal::SelectSubmapOwner(db, submap.submap_id));
  if (owner && *owner != submap.robot_id) return internal::ForeignSubmapError(submap, *owner);
  Inserted inserted;
  inserted.submap = submap;
  inserted.submap.byte_size = blob.size();
  if (inserted.submap.uploaded_unix_ms == 0) inserted.submap.uploaded_unix_ms = now_ms;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(inserted.submap.version,
                                 internal::SelectNextVersion(db, submap.submap_id));

  ATLAS_STORAGE_RETURN_IF_ERROR(
      internal::InsertRobotIfNew(db, submap.robot_id, inserted.submap.uploaded_unix_ms));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::InsertSubmapRow(db, inserted.submap));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      internal::InsertBlobRow(db, submap.submap_id, inserted.submap.version, blob));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      internal::RecordLastVersion(db, submap.submap_id, inserted.submap.version));
  if (queue_job) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        inserted.job, internal::InsertQueuedJob(db, submap.submap_id, inserted.submap.version,
                                                JobKind::kUpload, now_ms));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return inserted;
}

absl::StatusOr<SubmapRecord> internal::SqliteAtlasDb::GetSubmap(std::string_view submap_id,
                                                                uint32_t version) {
  return internal::SelectSubmap(handle(), submap_id, version);
}

absl::StatusOr<std::string> internal::SqliteAtlasDb::GetSubmapBlob(std::string_view submap_id,
                                                                   uint32_t version) {
  return internal::SelectSubmapBlob(handle(), submap_id, version);
}

absl::StatusOr<uint64_t> internal::SqliteAtlasDb::StoredBlobBytes() {
  return internal::SumBlobBytes(handle());
}

absl::StatusOr<std::vector<SubmapRecord>> internal::SqliteAtlasDb::ListLatestSubmaps(
    std::string_view robot_id) {
  return internal::SelectLatestSubmaps(handle(), robot_id);
}

absl::StatusOr<AtlasDb::Deleted> internal::SqliteAtlasDb::DeleteSubmap(
    std::string_view submap_id, const std::function<absl::Status(AtlasDb&)>& relink) {
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t stored,
                                 internal::CountSubmapVersions(db, submap_id));
  if (stored == 0) return internal::SubmapIdNotFound("delete submap", submap_id);
  Deleted deleted;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      deleted.edges, internal::DeleteEdgesTouching(db, submap_id, /*method_prefix=*/""));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeleteJobsOf(db, submap_id).status());
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeleteAnchorPin(db, submap_id));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(deleted.versions, internal::DeleteSubmapRows(db, submap_id));
  if (relink) {
    // Its calls on *this nest inside `scope`; an error here undoes the delete too.
    const absl::Status relinked = relink(*this);
    if (!relinked.ok()) {
      return absl::Status(relinked.code(), internal::Cat("storage: delete submap '", submap_id,
                                                         "': relink: ", relinked.message()));
    }
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return deleted;
}

absl::Status internal::SqliteAtlasDb::PinAnchor(std::string_view submap_id) {
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t stored,
                                 internal::CountSubmapVersions(db, submap_id));
  if (stored == 0) return internal::SubmapIdNotFound("pin anchor", submap_id);
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::UpsertAnchorPin(db, submap_id, internal::NowUnixMs()));
  return scope.Commit();
}

absl::StatusOr<std::vector<AtlasDb::AnchorPin>> internal::SqliteAtlasDb::ListAnchorPins() {
  return internal::SelectAnchorPins(handle());
}

absl::StatusOr<AtlasDb::BackupReport> internal::SqliteAtlasDb::Backup(const std::string& dest_path,
                                                                      const BackupParams& params,
                                                                      const BackupStop& stop) {
  return internal::BackupDatabase(handle(), dest_path, params, stop);
}

absl::StatusOr<AtlasDb::Counts> internal::SqliteAtlasDb::CountAll() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(handle(),
                         "SELECT (SELECT COUNT(*) FROM robots), "
                         "(SELECT COUNT(DISTINCT submap_id) FROM submaps), "
                         "(SELECT COUNT(*) FROM submaps), (SELECT COUNT(*) FROM edges), "
                         "(SELECT COUNT(*) FROM jobs WHERE state = ?1), "
                         "(SELECT COUNT(*) FROM jobs WHERE state = ?2)",
                         "count rows"));
  query.BindInt64(1, static_cast<int>(JobState::kQueued))
      .BindInt64(2, static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (!row) return absl::InternalError("storage: count rows: no answer");
  return internal::ReadCounts(query);
}

}  // namespace atlas::storage
