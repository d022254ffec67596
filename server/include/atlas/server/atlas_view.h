// The coordinator's one consistent picture of the atlas: the latest submaps, every edge, the
// components with their anchors and every submap's pose, as one immutable GraphModel. Readers
// (List/Get/Graph/Status/Region, candidate selection) take a snapshot without touching SQLite;
// every write that changes submaps, edges or anchors calls Refresh() inside the same serialised
// step, so a reader never sees a half-applied change.
//
// Thread safety: thread-safe. Snapshot() may be called from any thread at any time; Refresh()
// callers must hold the database connection (LockedDb::With) so refreshes are ordered like the
// writes they follow.
#pragma once

#include <memory>
#include <mutex>

#include "absl/status/status.h"
#include "atlas/server/graph_model.h"

namespace atlas::storage {
class AtlasDb;
}

namespace atlas::server {

class AtlasView {
 public:
  AtlasView();
  // Rebuilds the model from the database (submaps, edges, anchor pins) and publishes it.
  absl::Status Refresh(storage::AtlasDb& db);
  // The last published model; never null (empty before the first Refresh).
  std::shared_ptr<const GraphModel> Snapshot() const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const GraphModel> model_;
};

}  // namespace atlas::server
