// The coordinator's one consistent picture of the atlas: the latest submaps, every edge, the
// components with their anchors and every submap's pose, as one immutable GraphModel. Readers
// (List/Get/Graph/Status/Region, candidate selection) take a snapshot without touching SQLite;
// every write that changes submaps, edges or anchors calls Refresh() inside the same serialised
// step, so a reader never sees a half-applied change.
//
// After each successful Refresh() that follows a write, the change listener (if any) is called,
// still under the connection: the pose-graph optimisation uses it to learn that the graph moved.
//
// A failed Refresh() keeps the last good model and marks the view stale; Current() then retries
// the rebuild before it answers, so a reader never gets a model older than the last write.
//
// Several nodes on one PostgreSQL atlas (TrackChanges): other nodes write without this view
// knowing, so every Refresh() also records the atlas's change counts, and Current() compares
// them with the stored ones (one small read) and rebuilds when another node changed the graph
// or the poses. No node then answers from a graph, or a submap version, older than the last
// commit of any node.
//
// Thread safety: thread-safe. Snapshot() may be called from any thread at any time; Refresh()
// callers must hold the database connection (LockedDb::With) so refreshes are ordered like the
// writes they follow.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/server/graph_model.h"
#include "atlas/server/locked_db.h"
#include "atlas/storage/atlas_db.h"

namespace atlas::server {

class AtlasView {
 public:
  AtlasView();
  // Rebuilds the model from the database (submaps, edges, anchor pins, the newest optimised
  // pose set) and publishes it. `notify`: call the change listener afterwards (false for the
  // optimisation's own refresh, which changes no edge).
  absl::Status Refresh(storage::AtlasDb& db, bool notify = true);
  // Track the atlas's change counts (several nodes); set once, before the first Refresh.
  void TrackChanges() { track_changes_ = true; }
  // Called after every notifying Refresh; set once, before the first Refresh. Must not block.
  void SetChangeListener(std::function<void()> listener);
  // The last published model; never null (empty before the first Refresh).
  std::shared_ptr<const GraphModel> Snapshot() const;
  // The last published model, rebuilt first (taking the connection) when no Refresh has
  // happened yet or the last one failed, or (tracking changes) another node changed the atlas.
  absl::StatusOr<std::shared_ptr<const GraphModel>> Current(LockedDb& db);
  // How many models were published (0 before the first Refresh).
  uint64_t generation() const;

 private:
  mutable std::mutex mutex_;
  std::function<void()> listener_;
  std::shared_ptr<const GraphModel> model_;
  uint64_t generation_ = 0;
  bool stale_ = true;
  bool track_changes_ = false;
  storage::AtlasDb::ChangeCounts counts_;  // what the published model was read at (tracking)
};

}  // namespace atlas::server
