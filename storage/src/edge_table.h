// Row operations on the edges and edge_scores tables. No transaction of their own: AtlasDb
// wraps them (an edge and its scores are written together).
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"

struct sqlite3;

namespace atlas::storage::internal {

// Inserts the edge as given (its edge_id is ignored; versions must be resolved) and its scores;
// returns the new edge_id.
absl::StatusOr<int64_t> InsertEdgeRows(sqlite3* db, const EdgeRecord& edge);
// NOT_FOUND naming the id.
absl::StatusOr<EdgeRecord> SelectEdge(sqlite3* db, int64_t edge_id);
// Every edge with its scores, by edge_id.
absl::StatusOr<std::vector<EdgeRecord>> SelectEdges(sqlite3* db);
// The edges with `submap_id` at either end, with their scores, by edge_id.
absl::StatusOr<std::vector<EdgeRecord>> SelectEdgesOf(sqlite3* db, std::string_view submap_id);
// True when an edge with this id is stored.
absl::StatusOr<bool> EdgeExists(sqlite3* db, int64_t edge_id);

// Deletes the edges with `submap_id` at either end whose method starts with `method_prefix`
// (case-sensitive; "" matches every method), and their scores. Returns how many edges.
absl::StatusOr<uint32_t> DeleteEdgesTouching(sqlite3* db, std::string_view submap_id,
                                             std::string_view method_prefix);
// Deletes one edge and its scores. NOT_FOUND naming the id.
absl::Status DeleteEdgeRow(sqlite3* db, int64_t edge_id);
// NOT_FOUND naming the id.
absl::Status UpdateEdgeStatus(sqlite3* db, int64_t edge_id, EdgeStatus status,
                              int64_t superseded_by);
absl::Status UpdateEdgePinned(sqlite3* db, int64_t edge_id, bool pinned);

}  // namespace atlas::storage::internal
