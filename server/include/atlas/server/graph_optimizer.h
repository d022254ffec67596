// Keeps the atlas's optimised poses up to date: every change of the graph (an edge added,
// rejected, pinned or removed, a submap added or deleted, an anchor moved) requests a run; runs
// happen one at a time on the worker pool, and requests that arrive meanwhile fold into one
// more run. A run optimises the components whose inputs changed since the last run (members,
// versions, anchor, edges), keeps the others' results, and stores the whole set as the next
// pose version, which it then publishes.
//
// Thread safety: thread-safe. Request() never blocks (it is called under the connection).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "atlas/server/atlas_view.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/pose_graph_optimizer.h"
#include "atlas/server/worker_pool.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

class GraphOptimizer {
 public:
  // All references must outlive the optimizer; `pool` is only used once Request() is called.
  GraphOptimizer(const PoseGraphParams& params, LockedDb& db, AtlasView& view, WorkerPool& pool,
                 std::shared_ptr<spdlog::logger> logger);

  // Asks for a run (or one more after the one running).
  void Request();
  // No run starts after this; a running one ends at its solver's next iteration.
  void Stop();

  struct Stats {
    uint64_t runs = 0;  // runs that stored a pose set
    uint64_t components_optimised = 0;
    int64_t pose_version = 0;  // the last one stored
    double last_run_seconds = 0.0;
  };
  Stats stats() const;

 private:
  void RunUntilClean();
  // One run over the published model; false when it was stopped or failed (logged).
  bool RunOnce();

  const PoseGraphParams params_;
  LockedDb& db_;
  AtlasView& view_;
  WorkerPool& pool_;
  std::shared_ptr<spdlog::logger> logger_;
  std::atomic<bool> stopped_{false};

  mutable std::mutex mutex_;
  bool scheduled_ = false;  // a run is queued or running
  bool dirty_ = false;      // a request came after the running one read the model
  Stats stats_;
};

}  // namespace atlas::server
