// What an alignment job works with: the services it shares with the rest of the server
// (database, caches, the published graph, the aligner, the shutdown token) and, per job, the job,
// its submap version and that version's prepared map, the time left and the stage reporting.
//
// Thread safety: JobServices' members are thread-safe; a JobContext belongs to the one worker
// thread running its job.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "atlas/alignment/aligner.h"
#include "atlas/server/atlas_view.h"
#include "atlas/server/job_events.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/prepared_cache.h"
#include "atlas/storage/atlas_db.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

struct JobLimits {
  double time_budget_seconds = 300.0;  // wall clock of one job, s
  int max_candidates = 8;              // stored submaps one upload is aligned against
  int threads_per_alignment = 1;       // threads of one Align()/Refine() call
};

struct JobServices {
  LockedDb& db;
  OctreeCache& trees;
  PreparedCache& prepared;
  AtlasView& view;
  JobEvents& events;
  const alignment::Aligner& aligner;
  const alignment::CancelToken& cancel;  // set when the server stops
  std::shared_ptr<spdlog::logger> logger;
  JobLimits limits;
  // One node of several on a PostgreSQL atlas: its id; a job another node took meanwhile is
  // left to that node. Empty: the only atlasd.
  std::string node_id;
};

// Writes the job's state to storage and publishes the stored record to watchers. Logs and
// returns the error when storage refuses.
absl::Status ReportJob(JobServices& services, uint64_t job_id, storage::JobState state,
                       const std::string& stage, const std::string& reason);

class JobContext {
 public:
  JobContext(JobServices& services, storage::JobRecord job, storage::SubmapRecord submap,
             alignment::PreparedMap prepared);

  JobServices& services() { return services_; }
  const alignment::Aligner& aligner() const { return services_.aligner; }
  const storage::JobRecord& job() const { return job_; }
  const storage::SubmapRecord& submap() const { return submap_; }
  const alignment::PreparedMap& prepared() const { return prepared_; }
  std::shared_ptr<const GraphModel> Snapshot() const { return services_.view.Snapshot(); }

  // Reports `stage` as what the running job does now.
  void Stage(const std::string& stage);
  // The prepared map of another submap version (cached, or prepared now).
  absl::StatusOr<alignment::PreparedMap> Prepare(const storage::SubmapRecord& other) const;
  // Options for one pair: the thread budget, the time left (capped by the aligner's per-pair
  // budget) and the shutdown token.
  alignment::AlignOptions PairOptions() const;
  double RemainingSeconds() const;
  bool cancelled() const { return services_.cancel.cancelled(); }

 private:
  JobServices& services_;
  const storage::JobRecord job_;
  const storage::SubmapRecord submap_;
  const alignment::PreparedMap prepared_;
  const std::chrono::steady_clock::time_point deadline_;
};

}  // namespace atlas::server
