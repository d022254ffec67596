// PgAtlasDb: edges, their statuses and pins, and the commit of an alignment job's edges.
#include <string>
#include <utility>

#include "clock.h"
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

// Every edge SELECT below starts with these columns and joins the scores (ReadEdges reads
// them by position), so an edge and its scores come from one statement, one snapshot. Repeated
// literally in each query rather than pasted together at run time.
#define ATLAS_PG_SELECT_EDGES                                                                 \
  "SELECT e.edge_id, e.from_submap_id, e.from_version, e.to_submap_id, e.to_version, "        \
  "e.transform, e.information, e.method, e.status, e.pinned, e.superseded_by, e.created_ms, " \
  "s.name, s.value_bits FROM edges AS e LEFT JOIN edge_scores AS s ON s.edge_id = e.edge_id "

// Rows come ordered by edge id, one per score (or one with NULL scores for an edge without).
absl::StatusOr<std::vector<EdgeRecord>> ReadEdges(const PgResult& rows) {
  std::vector<EdgeRecord> edges;
  for (int index = 0; index < rows.rows(); ++index) {
    const PgRow row = rows.Row(index);
    if (edges.empty() || edges.back().edge_id != row.ColumnInt64(0)) {
      ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord edge, ReadEdgeColumns(row));
      edges.push_back(std::move(edge));
    }
    if (!row.ColumnIsNull(12)) {
      edges.back().scores.emplace(row.ColumnText(12), BitsToDouble(row.ColumnInt64(13)));
    }
  }
  return edges;
}

absl::StatusOr<uint32_t> ResolveEnd(PgConnection& pg, const std::string& submap_id,
                                    uint32_t version, std::string_view what) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest, SelectPgLatestVersion(pg, submap_id));
  if (version == 0) {
    if (latest == 0) return EdgeEndNotFound(what, submap_id, 0);
    return latest;
  }
  PgArgs args;
  args.Text(submap_id).Int(version);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult found, pg.Exec("SELECT 1 FROM submaps WHERE submap_id = $1 AND version = $2", args,
                              Cat("find submap '", submap_id, "' v", version)));
  if (found.rows() == 0) return EdgeEndNotFound(what, submap_id, version);
  return version;
}

absl::Status CheckEdgeExists(PgConnection& pg, int64_t edge_id, std::string_view what) {
  PgArgs args;
  args.Int(edge_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgResult found, pg.Exec("SELECT 1 FROM edges WHERE edge_id = $1",
                                                         args, Cat("find edge ", edge_id)));
  if (found.rows() == 0) return EdgeNotFoundError(what, edge_id);
  return absl::OkStatus();
}

absl::StatusOr<int64_t> InsertEdgeRows(PgConnection& pg, const EdgeRecord& edge) {
  const std::string what = InsertName(edge);
  const std::string transform = EncodeMatrix4d(edge.T_from_to);
  const std::string information = EncodeInformation6d(edge.information);
  PgArgs args;
  args.Text(edge.from_submap_id)
      .Int(edge.from_version)
      .Text(edge.to_submap_id)
      .Int(edge.to_version)
      .Bytes(transform)
      .Bytes(information)
      .Text(edge.method)
      .Int(static_cast<int>(edge.status))
      .Int(edge.pinned ? 1 : 0)
      .Int(edge.superseded_by)
      .Int(edge.created_unix_ms);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult inserted,
      pg.Exec("INSERT INTO edges (from_submap_id, from_version, to_submap_id, to_version, "
              "transform, information, method, status, pinned, superseded_by, created_ms) "
              "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11) RETURNING edge_id",
              args, what));
  const int64_t edge_id = inserted.Row(0).ColumnInt64(0);
  for (const auto& [name, value] : edge.scores) {
    PgArgs score;
    score.Int(edge_id).Text(name).Int(DoubleToBits(value));
    ATLAS_STORAGE_RETURN_IF_ERROR(
        pg.Exec("INSERT INTO edge_scores (edge_id, name, value_bits) VALUES ($1, $2, $3)", score,
                Cat(what, " (scores)"))
            .status());
  }
  return edge_id;
}

// Inside a write unit: resolves the end versions (0 = latest), checks that both ends and a
// named replacement exist, and inserts; created_unix_ms 0 becomes now_ms.
absl::StatusOr<EdgeRecord> StoreEdge(PgConnection& pg, EdgeRecord edge, int64_t now_ms) {
  const std::string what = InsertName(edge);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.from_version,
                                 ResolveEnd(pg, edge.from_submap_id, edge.from_version, what));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.to_version,
                                 ResolveEnd(pg, edge.to_submap_id, edge.to_version, what));
  if (edge.superseded_by != 0) {
    ATLAS_STORAGE_RETURN_IF_ERROR(CheckEdgeExists(pg, edge.superseded_by, what));
  }
  if (edge.created_unix_ms == 0) edge.created_unix_ms = now_ms;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(edge.edge_id, InsertEdgeRows(pg, edge));
  return edge;
}

// Runs an UPDATE or DELETE of one edge by id ($1); NOT_FOUND when it touched none.
absl::Status RunOnOneEdge(PgConnection& pg, const char* sql, const PgArgs& args, int64_t edge_id,
                          std::string_view what) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgResult changed, pg.Exec(sql, args, what));
  if (changed.Changes() == 0) return EdgeNotFoundError(what, edge_id);
  return absl::OkStatus();
}

absl::Status UpdateEdgeStatus(PgConnection& pg, int64_t edge_id, EdgeStatus status,
                              int64_t superseded_by) {
  PgArgs args;
  args.Int(edge_id).Int(static_cast<int>(status)).Int(superseded_by);
  return RunOnOneEdge(pg, "UPDATE edges SET status = $2, superseded_by = $3 WHERE edge_id = $1",
                      args, edge_id, "set edge status");
}

absl::Status CheckStillLatest(PgConnection& pg,
                              const std::vector<std::pair<std::string, uint32_t>>& expected) {
  for (const auto& [submap_id, version] : expected) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const uint32_t latest, SelectPgLatestVersion(pg, submap_id));
    if (latest != version) return StaleVersionError(submap_id, latest, version);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<EdgeRecord>> StoreEdges(PgConnection& pg,
                                                   const std::vector<EdgeRecord>& edges,
                                                   int64_t now_ms) {
  std::vector<EdgeRecord> stored;
  stored.reserve(edges.size());
  for (const EdgeRecord& edge : edges) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord row, StoreEdge(pg, edge, now_ms));
    stored.push_back(std::move(row));
  }
  return stored;
}

}  // namespace

absl::StatusOr<EdgeRecord> PgAtlasDb::InsertEdge(const EdgeRecord& edge) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(EdgeRecord stored, StoreEdge(pg(), edge, NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return stored;
}

absl::StatusOr<EdgeRecord> PgAtlasDb::GetEdge(int64_t edge_id) {
  PgArgs args;
  args.Int(edge_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg().Exec(ATLAS_PG_SELECT_EDGES "WHERE e.edge_id = $1 ORDER BY s.name COLLATE \"C\"", args,
                "get edge"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<EdgeRecord> edges, ReadEdges(rows));
  if (edges.empty()) return EdgeNotFoundError("get edge", edge_id);
  return std::move(edges.front());
}

absl::StatusOr<std::vector<EdgeRecord>> PgAtlasDb::ListEdges() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows, pg().Exec(ATLAS_PG_SELECT_EDGES "ORDER BY e.edge_id, s.name COLLATE \"C\"",
                               PgArgs(), "list edges"));
  return ReadEdges(rows);
}

absl::StatusOr<std::vector<EdgeRecord>> PgAtlasDb::ListEdgesOf(std::string_view submap_id) {
  PgArgs args;
  args.Text(submap_id);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows,
      pg().Exec(ATLAS_PG_SELECT_EDGES "WHERE e.from_submap_id = $1 OR e.to_submap_id = $1 "
                                      "ORDER BY e.edge_id, s.name COLLATE \"C\"",
                args, Cat("list edges of submap '", submap_id, "'")));
  return ReadEdges(rows);
}

absl::Status PgAtlasDb::SetEdgeStatus(int64_t edge_id, EdgeStatus status, int64_t superseded_by) {
  const std::string what = Cat("set status of edge ", edge_id);
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateStatusChange(what, status, edge_id, superseded_by));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  if (superseded_by != 0) ATLAS_STORAGE_RETURN_IF_ERROR(CheckEdgeExists(pg(), superseded_by, what));
  ATLAS_STORAGE_RETURN_IF_ERROR(UpdateEdgeStatus(pg(), edge_id, status, superseded_by));
  return transaction.Commit();
}

absl::Status PgAtlasDb::SetEdgePinned(int64_t edge_id, bool pinned) {
  PgArgs args;
  args.Int(edge_id).Int(pinned ? 1 : 0);
  return RunOnOneEdge(pg(), "UPDATE edges SET pinned = $2 WHERE edge_id = $1", args, edge_id,
                      "set edge pinned");
}

absl::StatusOr<std::vector<EdgeRecord>> PgAtlasDb::ReplaceEdgesOf(
    std::string_view submap_id, const std::vector<std::string>& method_prefixes,
    const std::vector<EdgeRecord>& edges) {
  for (const EdgeRecord& edge : edges) ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  const int64_t now_ms = NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  for (const std::string& prefix : method_prefixes) {
    ATLAS_STORAGE_RETURN_IF_ERROR(DeletePgEdgesTouching(pg(), submap_id, prefix).status());
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<EdgeRecord> stored, StoreEdges(pg(), edges, now_ms));
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return stored;
}

absl::StatusOr<std::vector<EdgeRecord>> PgAtlasDb::CommitEdges(const EdgeCommit& commit) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateCommit(commit));
  const int64_t now_ms = NowUnixMs();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(pg()));
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckStillLatest(pg(), commit.expect_latest));
  if (commit.job_id != 0) {
    // First, so that a node whose lease was lost writes nothing at all.
    ATLAS_STORAGE_RETURN_IF_ERROR(UpdatePgJob(pg(), node_, commit.job_id, JobState::kDone, "done",
                                              commit.job_reason, now_ms));
  }
  for (const int64_t edge_id : commit.remove) {
    PgArgs args;
    args.Int(edge_id);
    ATLAS_STORAGE_RETURN_IF_ERROR(
        RunOnOneEdge(pg(), "DELETE FROM edges WHERE edge_id = $1", args, edge_id, "delete edge"));
  }
  // The inserts go before the status changes, which may name an insert's id. No change can
  // touch an insert otherwise (its id is not known to the caller), so the outcome is the same
  // as changing first.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(std::vector<EdgeRecord> inserted,
                                 StoreEdges(pg(), commit.insert, now_ms));
  for (const EdgeCommit::StatusChange& change : commit.status_changes) {
    int64_t superseded_by = change.superseded_by;
    if (change.superseded_by_insert >= 0) {
      superseded_by = inserted[static_cast<size_t>(change.superseded_by_insert)].edge_id;
    } else if (superseded_by != 0) {
      ATLAS_STORAGE_RETURN_IF_ERROR(
          CheckEdgeExists(pg(), superseded_by, StatusChangeName(change.edge_id)));
    }
    ATLAS_STORAGE_RETURN_IF_ERROR(
        UpdateEdgeStatus(pg(), change.edge_id, change.status, superseded_by));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(transaction.Commit());
  return inserted;
}

}  // namespace atlas::storage::internal
