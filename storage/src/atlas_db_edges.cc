// AtlasDb: edges, their statuses and pins, and the commit of an alignment job's edges.
#include <string>
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "atlas_db_impl.h"
#include "clock.h"
#include "edge_table.h"
#include "status_macros.h"
#include "str_cat.h"
#include "submap_table.h"
#include "validation.h"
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
    if (latest == 0) {
      return absl::NotFoundError(Cat("storage: ", what, ": submap '", submap_id, "' not found"));
    }
    return latest;
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool stored,
                                 internal::SubmapVersionExists(db, submap_id, version));
  if (!stored) {
    return absl::NotFoundError(
        Cat("storage: ", what, ": submap '", submap_id, "' version ", version, " not found"));
  }
  return version;
}

absl::Status CheckEdgeExists(sqlite3* db, int64_t edge_id, std::string_view what) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool stored, internal::EdgeExists(db, edge_id));
  if (!stored) return absl::NotFoundError(Cat("storage: ", what, ": edge ", edge_id, " not found"));
  return absl::OkStatus();
}

std::string InsertName(const EdgeRecord& edge) {
  return Cat("insert edge '", edge.from_submap_id, "' -> '", edge.to_submap_id, "'");
}

// Field checks that need no database: run before a write unit begins.
absl::Status ValidateNewEdge(const EdgeRecord& edge) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidateEdge(edge));
  return internal::ValidateSupersededBy(InsertName(edge), 0, edge.status, edge.superseded_by);
}

// Inside a write unit: resolves the end versions (0 = latest), checks that both ends and a
// named replacement exist, and inserts. created_unix_ms 0 becomes now_ms. The ends are checked
// here rather than by foreign keys: DeleteSubmap removes a submap's edges itself, and a
// superseded edge may outlive its replacement.
absl::StatusOr<EdgeRecord> StoreEdge(sqlite3* db, EdgeRecord edge, int64_t now_ms) {
  const std::string what = InsertName(edge);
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

std::string StatusChangeName(int64_t edge_id) {
  return Cat("commit edges: set status of edge ", edge_id);
}

absl::Status ValidateStatusChange(const AtlasDb::EdgeCommit::StatusChange& change,
                                  size_t insert_count) {
  const std::string what = StatusChangeName(change.edge_id);
  if (!internal::IsKnownEdgeStatus(change.status)) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": unknown status ", static_cast<int>(change.status)));
  }
  const int index = change.superseded_by_insert;
  if (index < -1 || (index >= 0 && static_cast<size_t>(index) >= insert_count)) {
    return absl::InvalidArgumentError(Cat("storage: ", what, ": superseded_by_insert ", index,
                                          " is not an index into the ", insert_count, " inserts"));
  }
  if (index < 0) {
    return internal::ValidateSupersededBy(what, change.edge_id, change.status,
                                          change.superseded_by);
  }
  if (change.status != EdgeStatus::kSuperseded || change.superseded_by != 0) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what,
            ": superseded_by_insert is for a superseded status without superseded_by"));
  }
  return absl::OkStatus();
}

absl::Status ValidateCommit(const AtlasDb::EdgeCommit& commit) {
  for (const EdgeRecord& edge : commit.insert) ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  for (const AtlasDb::EdgeCommit::StatusChange& change : commit.status_changes) {
    ATLAS_STORAGE_RETURN_IF_ERROR(ValidateStatusChange(change, commit.insert.size()));
  }
  return absl::OkStatus();
}

// ABORTED naming the first submap whose latest version is not the expected one.
absl::Status CheckStillLatest(sqlite3* db,
                              const std::vector<std::pair<std::string, uint32_t>>& expected) {
  for (const auto& [submap_id, version] : expected) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest,
                                   internal::SelectLatestVersion(db, submap_id));
    if (latest == version) continue;
    const std::string now =
        latest == 0 ? std::string("was deleted") : Cat("is at version ", latest);
    return absl::AbortedError(Cat("storage: commit edges: submap '", submap_id, "' ", now,
                                  ", not version ", version,
                                  " as the job saw it; nothing was written"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<EdgeRecord> AtlasDb::InsertEdge(const EdgeRecord& edge) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  sqlite3* db = impl_->db();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord stored, StoreEdge(db, edge, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return stored;
}

absl::StatusOr<EdgeRecord> AtlasDb::GetEdge(int64_t edge_id) {
  return internal::SelectEdge(impl_->db(), edge_id);
}

absl::StatusOr<std::vector<EdgeRecord>> AtlasDb::ListEdges() {
  return internal::SelectEdges(impl_->db());
}

absl::StatusOr<std::vector<EdgeRecord>> AtlasDb::ListEdgesOf(std::string_view submap_id) {
  return internal::SelectEdgesOf(impl_->db(), submap_id);
}

absl::Status AtlasDb::SetEdgeStatus(int64_t edge_id, EdgeStatus status, int64_t superseded_by) {
  const std::string what = Cat("set status of edge ", edge_id);
  if (!internal::IsKnownEdgeStatus(status)) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": unknown status ", static_cast<int>(status)));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(
      internal::ValidateSupersededBy(what, edge_id, status, superseded_by));
  sqlite3* db = impl_->db();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  if (superseded_by != 0) ATLAS_STORAGE_RETURN_IF_ERROR(CheckEdgeExists(db, superseded_by, what));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::UpdateEdgeStatus(db, edge_id, status, superseded_by));
  return scope.Commit();
}

absl::Status AtlasDb::SetEdgePinned(int64_t edge_id, bool pinned) {
  return internal::UpdateEdgePinned(impl_->db(), edge_id, pinned);
}

absl::StatusOr<std::vector<EdgeRecord>> AtlasDb::ReplaceEdgesOf(
    std::string_view submap_id, const std::vector<std::string>& method_prefixes,
    const std::vector<EdgeRecord>& edges) {
  for (const EdgeRecord& edge : edges) ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  sqlite3* db = impl_->db();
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

absl::StatusOr<std::vector<EdgeRecord>> AtlasDb::CommitEdges(const EdgeCommit& commit) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateCommit(commit));
  sqlite3* db = impl_->db();
  const int64_t now_ms = internal::NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(db));
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckStillLatest(db, commit.expect_latest));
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
          CheckEdgeExists(db, superseded_by, StatusChangeName(change.edge_id)));
    }
    ATLAS_STORAGE_RETURN_IF_ERROR(
        internal::UpdateEdgeStatus(db, change.edge_id, change.status, superseded_by));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return inserted;
}

}  // namespace atlas::storage
