// What makes an atlasd one node of several on a PostgreSQL atlas, on one thread with a database
// connection of its own (so no long upload on the shared one delays a renewal):
//   - registers the node and renews its heartbeat and the leases of its jobs every renewal
//     period;
//   - takes over the jobs whose leases ran out (their node died or stalled) and hands them to
//     the coordinator to run;
//   - while the node has idle workers, takes jobs that wait queued on busy nodes, so that all
//     nodes work off one queue;
//   - passes on every job change another node commits (LISTEN/NOTIFY), so that this node's
//     watchers see the jobs of every node: one listener for all watchers, no thread per watcher.
// (Graph changes of other nodes are seen by the AtlasView's change counts, on every read.)
// At shutdown: StopTakeovers() (no job is handed over any more), then, once the node's jobs
// ended or were cancelled, Stop() ends the thread (the leases were renewed until then) and
// Leave() hands the node's unfinished jobs to the other nodes at once and removes its
// registration.
//
// Thread safety: Start, Stop and Leave are called by the owner, one at a time; the callbacks
// run on the keeper's thread and must not call back into it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "atlas/storage/atlas_db.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

// This machine's host name ("unknown" when it cannot be read).
std::string HostName();
// An id for a node started now: "HOST:PID:START_MS", unique per start (a restarted node joins as
// a new node; its old registration is forgotten once silent long enough).
std::string NewNodeId();

class NodeKeeper {
 public:
  struct Params {
    double renew_seconds = 5.0;  // between renewals of the heartbeat and the leases, s
    // Registrations of nodes silent for longer are removed (by any node's renewal), s.
    double forget_after_seconds = 3600.0;
    int take_limit = 16;       // jobs taken over per renewal, at most
    int listen_wait_ms = 200;  // longest wait for job changes, ms (bounds how late Stop ends)
    // A job queued this long on a busy node is taken by this node when it has idle workers;
    // 0: never. Long enough that a node about to start its own job keeps it.
    double share_after_seconds = 2.0;
    double share_check_seconds = 0.5;  // between looks for such jobs while idle, s
  };
  struct Callbacks {
    std::function<void(const storage::JobRecord&)> taken;    // a job taken over: run it
    std::function<void(const storage::JobRecord&)> changed;  // another node changed a job
    std::function<int()> idle_workers;  // how many more jobs the node could start now
  };

  // `db`: opened with the node's id (AtlasDb::Params::node_id). `self`: host, pid, address.
  NodeKeeper(const Params& params, std::unique_ptr<storage::AtlasDb> db, storage::NodeRecord self,
             Callbacks callbacks, std::shared_ptr<spdlog::logger> logger);
  ~NodeKeeper();  // Stop()
  NodeKeeper(const NodeKeeper&) = delete;
  NodeKeeper& operator=(const NodeKeeper&) = delete;

  // Registers the node, then starts the thread (its first renewal takes over expired jobs at
  // once). The storage error when the registration fails.
  absl::Status Start();
  // Once it returns no `taken` callback runs or will run.
  void StopTakeovers();
  void Stop();
  // After Stop(): releases the node's unfinished jobs and removes its registration.
  absl::Status Leave();

 private:
  void Loop();
  void Renew();
  void ShareQueue();
  // Hands `jobs` to the coordinator unless takeovers stopped; `how` names them in the log.
  void HandOver(const absl::StatusOr<std::vector<storage::JobRecord>>& jobs, const char* how);
  void PassOnChanges(int wait_ms);

  const Params params_;
  std::unique_ptr<storage::AtlasDb> db_;
  const storage::NodeRecord self_;
  const Callbacks callbacks_;
  std::shared_ptr<spdlog::logger> logger_;
  std::atomic<bool> stop_{false};
  std::mutex takeover_mutex_;  // held while jobs are taken over and handed on
  bool takeovers_stopped_ = false;
  std::thread thread_;
};

}  // namespace atlas::server
