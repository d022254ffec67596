#include "edge_table.h"

#include <string>
#include <utility>

#include "codec.h"
#include "record_rows.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

// Every edge SELECT starts with these columns (ReadEdgeRows reads them by position) and joins
// the scores, so an edge and its scores come from one statement, one snapshot.
constexpr const char* kSelectEdgesWithScores =
    "SELECT e.edge_id, e.from_submap_id, e.from_version, e.to_submap_id, e.to_version, "
    "e.transform, e.information, e.method, e.status, e.pinned, e.superseded_by, e.created_ms, "
    "s.name, s.value_bits FROM edges AS e LEFT JOIN edge_scores AS s ON s.edge_id = e.edge_id ";

// Rows come ordered by edge id, one per score (or one with NULL scores for an edge without).
absl::StatusOr<std::vector<EdgeRecord>> ReadEdgeRows(Statement& query) {
  std::vector<EdgeRecord> edges;
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    if (edges.empty() || edges.back().edge_id != query.ColumnInt64(0)) {
      ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord edge, ReadEdgeColumns(query));
      edges.push_back(std::move(edge));
    }
    if (!query.ColumnIsNull(12)) {
      edges.back().scores.emplace(query.ColumnText(12), BitsToDouble(query.ColumnInt64(13)));
    }
  }
  return edges;
}

absl::Status EdgeNotFound(std::string_view what, int64_t edge_id) {
  return absl::NotFoundError(Cat("storage: ", what, ": edge ", edge_id, " not found"));
}

// Runs an UPDATE or DELETE of one edge by id (?1); NOT_FOUND when it touched none.
absl::Status RunOnOneEdge(Statement& statement, int64_t edge_id) {
  ATLAS_STORAGE_RETURN_IF_ERROR(statement.Run());
  if (statement.Changes() == 0) return EdgeNotFound(statement.what(), edge_id);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<int64_t> InsertEdgeRows(sqlite3* db, const EdgeRecord& edge) {
  const std::string name =
      Cat("insert edge '", edge.from_submap_id, "' -> '", edge.to_submap_id, "'");
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db,
                         "INSERT INTO edges (from_submap_id, from_version, to_submap_id, "
                         "to_version, transform, information, method, status, pinned, "
                         "superseded_by, created_ms) "
                         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
                         name));
  const std::string transform = EncodeMatrix4d(edge.T_from_to);
  const std::string information = EncodeInformation6d(edge.information);
  insert.BindText(1, edge.from_submap_id)
      .BindInt64(2, edge.from_version)
      .BindText(3, edge.to_submap_id)
      .BindInt64(4, edge.to_version)
      .BindBlob(5, transform)
      .BindBlob(6, information)
      .BindText(7, edge.method)
      .BindInt64(8, static_cast<int>(edge.status))
      .BindInt64(9, edge.pinned ? 1 : 0)
      .BindInt64(10, edge.superseded_by)
      .BindInt64(11, edge.created_unix_ms);
  ATLAS_STORAGE_RETURN_IF_ERROR(insert.Run());
  const int64_t edge_id = insert.LastInsertRowId();

  if (!edge.scores.empty()) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        Statement score, Statement::Prepare(db,
                                            "INSERT INTO edge_scores (edge_id, name, value_bits) "
                                            "VALUES (?1, ?2, ?3)",
                                            Cat(name, " (scores)")));
    for (const auto& [score_name, value] : edge.scores) {
      score.BindInt64(1, edge_id).BindText(2, score_name).BindInt64(3, DoubleToBits(value));
      ATLAS_STORAGE_RETURN_IF_ERROR(score.Run());
      score.Reset();
    }
  }
  return edge_id;
}

absl::StatusOr<EdgeRecord> SelectEdge(sqlite3* db, int64_t edge_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(
          db, std::string(kSelectEdgesWithScores) + "WHERE e.edge_id = ?1 ORDER BY s.name",
          "get edge"));
  query.BindInt64(1, edge_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<EdgeRecord> edges, ReadEdgeRows(query));
  if (edges.empty()) return EdgeNotFound("get edge", edge_id);
  return std::move(edges.front());
}

absl::StatusOr<std::vector<EdgeRecord>> SelectEdges(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, std::string(kSelectEdgesWithScores) + "ORDER BY e.edge_id, s.name",
                         "list edges"));
  return ReadEdgeRows(query);
}

absl::StatusOr<std::vector<EdgeRecord>> SelectEdgesOf(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query, Statement::Prepare(db,
                                          std::string(kSelectEdgesWithScores) +
                                              "WHERE e.from_submap_id = ?1 OR e.to_submap_id = ?1 "
                                              "ORDER BY e.edge_id, s.name",
                                          Cat("list edges of submap '", submap_id, "'")));
  query.BindText(1, submap_id);
  return ReadEdgeRows(query);
}

absl::StatusOr<bool> EdgeExists(sqlite3* db, int64_t edge_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT 1 FROM edges WHERE edge_id = ?1", Cat("find edge ", edge_id)));
  query.BindInt64(1, edge_id);
  return query.Step();
}

absl::StatusOr<uint32_t> DeleteEdgesTouching(sqlite3* db, std::string_view submap_id,
                                             std::string_view method_prefix) {
  // substr() rather than LIKE: LIKE is case-insensitive and treats '%' and '_' in the prefix as
  // wildcards. Scores go with their edge (ON DELETE CASCADE).
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement erase,
      Statement::Prepare(
          db,
          "DELETE FROM edges WHERE (from_submap_id = ?1 OR to_submap_id = ?1) "
          "AND substr(method, 1, length(?2)) = ?2",
          Cat("delete edges of submap '", submap_id, "' with method '", method_prefix, "*'")));
  erase.BindText(1, submap_id).BindText(2, method_prefix);
  ATLAS_STORAGE_RETURN_IF_ERROR(erase.Run());
  return static_cast<uint32_t>(erase.Changes());
}

absl::Status DeleteEdgeRow(sqlite3* db, int64_t edge_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement erase,
      Statement::Prepare(db, "DELETE FROM edges WHERE edge_id = ?1", "delete edge"));
  erase.BindInt64(1, edge_id);
  return RunOnOneEdge(erase, edge_id);
}

absl::Status UpdateEdgeStatus(sqlite3* db, int64_t edge_id, EdgeStatus status,
                              int64_t superseded_by) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement update,
      Statement::Prepare(db, "UPDATE edges SET status = ?2, superseded_by = ?3 WHERE edge_id = ?1",
                         "set edge status"));
  update.BindInt64(1, edge_id).BindInt64(2, static_cast<int>(status)).BindInt64(3, superseded_by);
  return RunOnOneEdge(update, edge_id);
}

absl::Status UpdateEdgePinned(sqlite3* db, int64_t edge_id, bool pinned) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement update,
      Statement::Prepare(db, "UPDATE edges SET pinned = ?2 WHERE edge_id = ?1", "set edge pinned"));
  update.BindInt64(1, edge_id).BindInt64(2, pinned ? 1 : 0);
  return RunOnOneEdge(update, edge_id);
}

}  // namespace atlas::storage::internal
