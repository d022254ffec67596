#include "atlas/server/job_context.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "atlas/server/submap_trees.h"

namespace atlas::server {

absl::Status ReportJob(JobServices& services, uint64_t job_id, storage::JobState state,
                       const std::string& stage, const std::string& reason) {
  absl::StatusOr<storage::JobRecord> stored =
      services.db.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::JobRecord> {
        if (auto status = db.UpdateJob(job_id, state, stage, reason); !status.ok()) return status;
        return db.GetJob(job_id);
      });
  if (!stored.ok()) {
    services.logger->error("event=job_update_failed job_id={} stage=\"{}\" error=\"{}\"", job_id,
                           stage, std::string(stored.status().message()));
    return stored.status();
  }
  services.events.Publish(*stored);
  return absl::OkStatus();
}

JobContext::JobContext(JobServices& services, storage::JobRecord job, storage::SubmapRecord submap,
                       alignment::PreparedMap prepared)
    : services_(services),
      job_(std::move(job)),
      submap_(std::move(submap)),
      prepared_(std::move(prepared)),
      deadline_(std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(services.limits.time_budget_seconds))) {}

void JobContext::Stage(const std::string& stage) {
  services_.logger->info("event=job_stage job_id={} submap_id={} stage=\"{}\"", job_.job_id,
                         submap_.submap_id, stage);
  // A stage that cannot be recorded is logged by ReportJob; the work itself goes on.
  (void)ReportJob(services_, job_.job_id, storage::JobState::kRunning, stage, "");
}

absl::StatusOr<alignment::PreparedMap> JobContext::Prepare(
    const storage::SubmapRecord& other) const {
  alignment::RunOptions options;
  options.threads = services_.limits.threads_per_alignment;
  options.time_budget_seconds = std::max(0.1, RemainingSeconds());
  options.cancel = &services_.cancel;
  return services_.prepared.GetOrPrepare(
      other, services_.aligner,
      [&] { return LoadSubmapTree(services_.db, services_.trees, other); }, options);
}

alignment::AlignOptions JobContext::PairOptions() const {
  alignment::AlignOptions options;
  options.threads = services_.limits.threads_per_alignment;
  options.time_budget_seconds =
      std::max(0.1, std::min(RemainingSeconds(), services_.aligner.params().time_budget_seconds));
  options.cancel = &services_.cancel;
  return options;
}

double JobContext::RemainingSeconds() const {
  return std::chrono::duration<double>(deadline_ - std::chrono::steady_clock::now()).count();
}

}  // namespace atlas::server
