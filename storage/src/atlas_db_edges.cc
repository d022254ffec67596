// SqliteAtlasDb: edges, their statuses and pins, and the commit of an alignment job's edges.
#include <string>
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "clock.h"
#include "edge_table.h"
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

namespace {

// The version an edge end relates: `version`, or the latest when 0. NOT_FOUND when that
// submap (version) is not stored.
absl::StatusOr<uint32_t> ResolveEnd(sqlite3* db, const std::string& submap_id, uint32_t version,
                                    std::string_view what) {
  if (version == 0) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest,
                                   internal::SelectLatestVersion(db, submap_id));
    if (latest == 0) return internal::EdgeEndNotFound(what, submap_id, 0);
    return latest;
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool stored,
                                 internal::SubmapVersionExists(db, submap_id, version));
  if (!stored) return internal::EdgeEndNotFound(what, submap_id, version);
  return version;
}

absl::Status CheckEdgeExists(sqlite3* db, int64_t edge_id, std::string_view what) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool stored, internal::EdgeExists(db, edge_id));
  if (!stored) return internal::EdgeNotFoundError(what, edge_id);
  return absl::OkStatus();
}

// Inside a write unit: resolves the end versions (0 = latest), checks that both ends and a
// named replacement exist, and inserts. created_unix_ms 0 becomes now_ms. The ends are checked
// here rather than by foreign keys: DeleteSubmap removes a submap's edges itself, and a
// superseded edge may outlive its replacement.
absl::StatusOr<EdgeRecord> StoreEdge(sqlite3* db, EdgeRecord edge, int64_t now_ms) {
  const std::string what = internal::InsertName(edge);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.from_version,
                                 ResolveEnd(db, edge.from_submap_id, edge.from_version, what));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.to_version,
                                 ResolveEnd(db, edge.to_submap_id, edge.to_version, what));
  if (edge.superseded_by != 0) {
    ATLAS_STORAGE_RETURN_IF_ERROR(CheckEdgeExists(db, edge.superseded_by, what));
  }
  if (edge.created_unix_ms == 0) edge.created_unix_ms = now_ms;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.edge_id, internal::InsertEdgeRows(db, edge));
  return edge;
}

// ABORTED naming the first submap whose latest version is not the expected one.
absl::Status CheckStillLatest(sqlite3* db,
                              const std::vector<std::pair<std::string, uint32_t>>& expected) {
  for (const auto& [submap_id, version] : expected) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest,
                                   internal::SelectLatestVersion(db, submap_id));
    if (latest != version) return internal::StaleVersionError(submap_id, latest, version);
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<EdgeRecord> internal::SqliteAtlasDb::InsertEdge(const EdgeRecord& edge) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateNewEdge(edge));
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord stored, StoreEdge(db, edge, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return stored;
}

absl::StatusOr<EdgeRecord> internal::SqliteAtlasDb::GetEdge(int64_t edge_id) {
  return internal::SelectEdge(handle(), edge_id);
}

absl::StatusOr<std::vector<EdgeRecord>> internal::SqliteAtlasDb::ListEdges() {
  return internal::SelectEdges(handle());
}

absl::StatusOr<std::vector<EdgeRecord>> internal::SqliteAtlasDb::ListEdgesOf(
    std::string_view submap_id) {
  return internal::SelectEdgesOf(handle(), submap_id);
}

absl::Status internal::SqliteAtlasDb::SetEdgeStatus(int64_t edge_id, EdgeStatus status,
                                                    int64_t superseded_by) {
  const std::string what = Cat("set status of edge ", edge_id);
  ATLAS_STORAGE_RETURN_IF_ERROR(
      internal::ValidateStatusChange(what, status, edge_id, superseded_by));
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  if (superseded_by != 0) ATLAS_STORAGE_RETURN_IF_ERROR(CheckEdgeExists(db, superseded_by, what));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::UpdateEdgeStatus(db, edge_id, status, superseded_by));
  return scope.Commit();
}

absl::Status internal::SqliteAtlasDb::SetEdgePinned(int64_t edge_id, bool pinned) {
  return internal::UpdateEdgePinned(handle(), edge_id, pinned);
}

absl::StatusOr<std::vector<EdgeRecord>> internal::SqliteAtlasDb::ReplaceEdgesOf(
    std::string_view submap_id, const std::vector<std::string>& method_prefixes,
    const std::vector<EdgeRecord>& edges) {
  for (const EdgeRecord& edge : edges)
    ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateNewEdge(edge));
  sqlite3* db = handle();
  const int64_t now_ms = internal::NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  for (const std::string& prefix : method_prefixes) {
    ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeleteEdgesTouching(db, submap_id, prefix).status());
  }
  std::vector<EdgeRecord> stored;
  stored.reserve(edges.size());
  for (const EdgeRecord& edge : edges) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord row, StoreEdge(db, edge, now_ms));
    stored.push_back(std::move(row));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return stored;
}

absl::StatusOr<std::vector<EdgeRecord>> internal::SqliteAtlasDb::CommitEdges(
    const EdgeCommit& commit) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateCommit(commit));
  sqlite3* db = handle();
  const int64_t now_ms = internal::NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckStillLatest(db, commit.expect_latest));
  if (commit.job_id != 0) {
    ATLAS_STORAGE_RETURN_IF_ERROR(internal::UpdateJobRow(db, commit.job_id, JobState::kDone, "done",
                                                         commit.job_reason, now_ms));
  }
  for (const int64_t edge_id : commit.remove) {
    ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeleteEdgeRow(db, edge_id));
  }
  // The inserts go before the status changes, which may name an insert's id. No change can
  // touch an insert otherwise (its id is not known to the caller), so the outcome is the same
  // as changing first.
  std::vector<EdgeRecord> inserted;
  inserted.reserve(commit.insert.size());
  for (const EdgeRecord& edge : commit.insert) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord row, StoreEdge(db, edge, now_ms));
    inserted.push_back(std::move(row));
  }
  for (const EdgeCommit::StatusChange& change : commit.status_changes) {
    int64_t superseded_by = change.superseded_by;
    if (change.superseded_by_insert >= 0) {
      superseded_by = inserted[static_cast<size_t>(change.superseded_by_insert)].edge_id;
    } else if (superseded_by != 0) {
      ATLAS_STORAGE_RETURN_IF_ERROR(
          CheckEdgeExists(db, superseded_by, internal::StatusChangeName(change.edge_id)));
    }
    ATLAS_STORAGE_RETURN_IF_ERROR(
        internal::UpdateEdgeStatus(db, change.edge_id, change.status, superseded_by));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return inserted;
}

}  // namespace atlas::storage
