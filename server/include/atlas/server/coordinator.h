// The coordinator owns the flow of the atlas: validate and store an upload together with its job
// (one transaction), queue the job on the bounded worker pool (where the aligner links it into
// the atlas), serve reads, region maps and the graph, let an admin correct the graph, and stop
// cleanly. It speaks storage and alignment types; the gRPC layer converts.
//
// Reads of the graph (List/Get/Graph/Status/Region) come from one published snapshot (AtlasView),
// which every write refreshes in the same locked step as the write itself.
//
// Thread safety: thread-safe. The database connection is shared behind one mutex (LockedDb);
// holding it is also what serialises the jobs' commit steps and the graph refreshes after them.
// Several nodes on one PostgreSQL atlas (Params::node_id): the database's write lock serialises
// the commits of all nodes, and the published graph is read again whenever another node changed
// the atlas (AtlasView's change counts).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/aligner.h"
#include "atlas/server/atlas_view.h"
#include "atlas/server/graph_model.h"
#include "atlas/server/graph_optimizer.h"
#include "atlas/server/job_events.h"
#include "atlas/server/job_runner.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/node_keeper.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/prepared_cache.h"
#include "atlas/server/region_service.h"
#include "atlas/server/temp_file.h"
#include "atlas/server/worker_pool.h"
#include "atlas/storage/atlas_db.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

class Coordinator {
 public:
  struct Params {
    int workers = 1;                               // worker threads
    int queue_capacity = 256;                      // jobs queued or running at once
    uint64_t max_upload_bytes = 512ull << 20;      // largest octree upload, bytes
    uint64_t max_total_bytes = 0;                  // stored octree bytes (all versions); 0 = no cap
    uint64_t cache_bytes = 1ull << 30;             // decoded-octree cache, bytes
    int region_threads = 1;                        // threads fusing the parts of one region query
    uint64_t prepared_cache_bytes = 512ull << 20;  // prepared-map cache, bytes
    RegionLimits region_limits;                    // what one region query may build and return
    JobLimits jobs;                                // time budget, candidates, threads per job
    PoseGraphParams pose_graph;                    // the optimisation after each graph change
    // The database file: backups are made next to it, through a connection of their own.
    // Empty, ":memory:" or a PostgreSQL URL = no file, so Backup() is refused.
    std::string db_path;
    // One node of several on a PostgreSQL atlas (db_path): the id `db` was opened with, so its
    // jobs are leased to this node. Empty: the only atlasd, which re-queues the jobs a previous
    // run left unfinished at Start().
    std::string node_id;
    int64_t job_lease_ms = 30000;  // the node's job leases, ms (as `db` was opened with)
    NodeKeeper::Params node;       // renewals and takeovers, when node_id is set
  };
  // `aligner`: created (and so validated) from the configuration at start-up.
  Coordinator(const Params& params, std::unique_ptr<storage::AtlasDb> db,
              alignment::Aligner aligner, std::shared_ptr<spdlog::logger> logger);
  ~Coordinator();  // Shutdown(0 s) if not done
  Coordinator(const Coordinator&) = delete;
  Coordinator& operator=(const Coordinator&) = delete;

  // Publishes the stored graph, queues again the jobs a previous run left queued or running,
  // and removes the backup copies it left. A node of several queues nothing here: JoinCluster
  // does, taking the jobs whose leases ran out.
  absl::Status Start();
  // A node of several (Params::node_id): registers the node, serving at `address`, and starts
  // its keeper (leases, takeovers, other nodes' job changes). Does nothing for the only atlasd.
  absl::Status JoinCluster(const std::string& address);
  // Stops taking uploads and starting jobs, lets running jobs finish within `grace`, then
  // cancels the alignments still running (their jobs are queued again for the next start) and
  // joins the pool.
  void Shutdown(std::chrono::milliseconds grace);

  // `submap`: ids, format and hint filled; the rest is computed here. Errors: INVALID_ARGUMENT
  // (empty ids or ids with control characters, not an octree, truncated, no known voxels, self
  // reference), NOT_FOUND (relative reference not stored when the upload is inserted),
  // RESOURCE_EXHAUSTED (too large, the stored total would pass max_total_bytes, job queue full),
  // UNAVAILABLE (stopping), or the status of `stop` (asked just before the insert: a caller that
  // went away stores nothing).
  absl::StatusOr<storage::AtlasDb::Inserted> Upload(storage::SubmapRecord submap, std::string bytes,
                                                    const alignment::StopCheck& stop = {});
  // RESOURCE_EXHAUSTED when an upload of `bytes` is above max_upload_bytes.
  absl::Status CheckUploadSize(uint64_t bytes) const;
  // Deletes every version of the submap. `only_robot_id` set: PERMISSION_DENIED unless the
  // submap belongs to that robot (checked under the same lock as the delete).
  absl::StatusOr<storage::AtlasDb::Deleted> Delete(const std::string& submap_id,
                                                   std::string_view only_robot_id = {});
  // Queues a job of `kind` (e.g. kRealign) for the submap's latest version. Errors: NOT_FOUND
  // (unknown id), RESOURCE_EXHAUSTED (job queue full), UNAVAILABLE (stopping).
  absl::StatusOr<storage::JobRecord> QueueJob(const std::string& submap_id, storage::JobKind kind);
  absl::StatusOr<std::pair<storage::SubmapRecord, std::string>> GetSubmap(
      const std::string& submap_id, uint32_t version);
  // The published graph: latest versions, edges, components and poses.
  absl::StatusOr<std::shared_ptr<const GraphModel>> Graph();
  // `stop` (optional) is asked during the build, and so is the stopping flag: UNAVAILABLE once
  // Shutdown began.
  absl::StatusOr<RegionResult> QueryRegion(const RegionQuery& query,
                                           const alignment::StopCheck& stop = {});
  // The same for a 2D grid of the region.
  absl::StatusOr<GridResult> QueryGrid(const GridQuery& query,
                                       const alignment::StopCheck& stop = {});
  absl::StatusOr<storage::JobRecord> GetJob(uint64_t job_id);
  absl::StatusOr<std::vector<storage::JobRecord>> ListJobs(bool active_only);

  struct StatusSnapshot {
    storage::AtlasDb::Counts counts;
    uint64_t components = 0;
    uint32_t queued_jobs = 0;
    uint32_t running_jobs = 0;
    // Several nodes: this node's id, every registered node, and the queued and running jobs
    // (each with the node holding its lease). Empty for the only atlasd.
    std::string node_id;
    std::vector<storage::NodeRecord> nodes;
    std::vector<storage::JobRecord> active_jobs;
    int64_t job_lease_ms = 0;
  };
  absl::StatusOr<StatusSnapshot> Status();

  // Admin control of the graph; each change is stored and published in one locked step.
  // The edges touching `submap_id` (every edge when empty). NOT_FOUND for an unknown submap.
  absl::StatusOr<std::vector<storage::EdgeRecord>> ListEdges(const std::string& submap_id);
  // Keeps the edge as rejected: it never joins or places submaps again. NOT_FOUND naming it.
  absl::StatusOr<storage::EdgeRecord> RejectEdge(int64_t edge_id);
  // Protects a usable edge from re-validation. FAILED_PRECONDITION for a rejected or superseded
  // edge (pinning would not bring it back).
  absl::StatusOr<storage::EdgeRecord> PinEdge(int64_t edge_id);
  // Stores T_from_to as a manual, pinned edge between the latest versions of both submaps.
  // INVALID_ARGUMENT for a bad id, the same submap twice or a non-rigid transform; NOT_FOUND
  // naming the submap(s) that do not exist.
  absl::StatusOr<storage::EdgeRecord> LinkSubmaps(const std::string& from_submap_id,
                                                  const std::string& to_submap_id,
                                                  const Eigen::Matrix4d& T_from_to);
  // Queues the full search again (a realign job) for the submap's latest version. NOT_FOUND,
  // RESOURCE_EXHAUSTED (queue full), UNAVAILABLE (stopping).
  absl::StatusOr<storage::JobRecord> Realign(const std::string& submap_id);
  // Makes the submap its component's anchor (the component's frame becomes its frame); returns
  // the component as published afterwards. NOT_FOUND for an unknown submap.
  absl::StatusOr<GraphModel::ComponentInfo> SetAnchor(const std::string& submap_id);

  // An online copy of the whole database in a temporary file next to it (BackupCopyPath;
  // removed when `file` goes away). The copy is made through a connection of its own, in page
  // steps, so uploads, jobs and reads go on meanwhile through the shared one. `stop` is asked
  // before the copy, between its steps and after it. Errors: FAILED_PRECONDITION for an atlas
  // without a database file (in memory, or on PostgreSQL); once StopBackups() or Shutdown began
  // UNAVAILABLE, or else the code of `stop`'s status, with a message saying the backup was
  // cancelled (the unfinished copy is removed); or the storage's error.
  struct BackupCopy {
    std::unique_ptr<TempFile> file;
    storage::AtlasDb::BackupReport report;
    int schema_version = 0;  // the copy's PRAGMA user_version
  };
  absl::StatusOr<BackupCopy> Backup(const alignment::StopCheck& stop = {});
  // Ends running backups (their copies, and the streams that send them) at their next step, and
  // refuses new ones. Called first at shutdown: a backup is cheap to make again and should not
  // hold the shutdown grace that uploads and jobs need.
  void StopBackups() { backups_stopped_ = true; }
  bool backups_stopped() const { return backups_stopped_ || stopping_; }

  JobEvents& events() { return events_; }
  OctreeCache& cache() { return cache_; }
  PreparedCache& prepared() { return prepared_; }
  AtlasView& view() { return view_; }
  RegionService& regions() { return regions_; }
  GraphOptimizer& optimizer() { return optimizer_; }
  const Params& params() const { return params_; }
  int workers() const { return pool_.threads(); }
  bool stopping() const { return stopping_; }
  const std::string& node_id() const { return params_.node_id; }

 private:
  // The caller's stop check (optional) joined with the stopping flag, for region builds.
  alignment::StopCheck RegionStop(const alignment::StopCheck& stop) const;
  void Enqueue(uint64_t job_id, bool reserved);
  // Removes the backup copies a killed atlasd left beside the database (logged; a failure only
  // leaves them there).
  void RemoveStaleBackupCopies();
  // Publishes the graph after a write; the caller holds the connection. A failure is logged and
  // leaves the view stale, so the next read rebuilds it.
  void RefreshView(storage::AtlasDb& db);
  // Runs `change` on an existing edge and publishes the result. NOT_FOUND naming the id.
  absl::StatusOr<storage::EdgeRecord> ChangeEdge(
      int64_t edge_id,
      const std::function<absl::Status(storage::AtlasDb&, const storage::EdgeRecord&)>& change);

  const Params params_;
  std::shared_ptr<spdlog::logger> logger_;
  LockedDb db_;
  OctreeCache cache_;
  PreparedCache prepared_;
  AtlasView view_;
  JobEvents events_;
  const alignment::Aligner aligner_;
  alignment::CancelToken cancel_;  // set once the shutdown grace is over
  std::atomic<bool> stopping_{false};
  std::atomic<uint64_t> backups_made_{0};  // numbers the backups' temporary files
  std::atomic<bool> backups_stopped_{false};
  JobRunner runner_;
  RegionService regions_;
  GraphOptimizer optimizer_;            // uses pool_, which is destroyed (joined) before it
  std::unique_ptr<NodeKeeper> keeper_;  // several nodes only; stopped before the pool joins
  WorkerPool pool_;  // last: destroyed (joined) first, while everything its tasks use lives
  bool shut_down_ = false;
};

}  // namespace atlas::server
