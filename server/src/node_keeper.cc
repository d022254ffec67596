#include "atlas/server/node_keeper.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"

namespace atlas::server {
namespace {

using Clock = std::chrono::steady_clock;

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string NewNodeId() {
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  return absl::StrCat(HostName(), ":", ::getpid(), ":", now_ms);
}

NodeKeeper::NodeKeeper(const Params& params, std::unique_ptr<storage::AtlasDb> db,
                       storage::NodeRecord self, Callbacks callbacks,
                       std::shared_ptr<spdlog::logger> logger)
    : params_(params),
      db_(std::move(db)),
      self_(std::move(self)),
      callbacks_(std::move(callbacks)),
      logger_(std::move(logger)) {}

NodeKeeper::~NodeKeeper() { Stop(); }

absl::Status NodeKeeper::Start() {
  if (absl::Status status = db_->RegisterNode(self_); !status.ok()) return status;
  // Listening starts before the thread, so no change committed after Start() is missed.
  if (auto first = db_->WaitJobChanges(0); !first.ok()) return first.status();
  thread_ = std::thread([this] { Loop(); });
  return absl::OkStatus();
}

void NodeKeeper::StopTakeovers() {
  std::lock_guard<std::mutex> lock(takeover_mutex_);
  takeovers_stopped_ = true;
}

void NodeKeeper::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

absl::Status NodeKeeper::Leave() { return db_->LeaveCluster(); }

void NodeKeeper::Loop() {
  const bool sharing = params_.share_after_seconds > 0;
  Clock::time_point next_renewal = Clock::now();
  // Never due when sharing is off, so the listen waits stay long.
  Clock::time_point next_share = sharing ? Clock::now() : Clock::time_point::max();
  while (!stop_) {
    const Clock::time_point now = Clock::now();
    if (now >= next_renewal) {
      Renew();
      next_renewal = now + Seconds(params_.renew_seconds);
      continue;
    }
    if (now >= next_share) {
      ShareQueue();
      next_share = now + Seconds(params_.share_check_seconds);
    }
    const Clock::time_point next = std::min(next_renewal, next_share);
    const auto until_next =
        std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
    PassOnChanges(
        static_cast<int>(std::clamp<int64_t>(until_next, 1, std::max(1, params_.listen_wait_ms))));
  }
}

void NodeKeeper::Renew() {
  const auto forget_ms = static_cast<int64_t>(params_.forget_after_seconds * 1000.0);
  absl::StatusOr<uint32_t> leases = db_->RenewLeases(forget_ms);
  if (absl::IsNotFound(leases.status())) {
    // Another node forgot this one while it was silent: register again, renew next time.
    logger_->warn("event=node_reregister node_id={}", self_.node_id);
    const absl::Status registered = db_->RegisterNode(self_);
    leases = registered.ok() ? absl::StatusOr<uint32_t>(0u) : absl::StatusOr<uint32_t>(registered);
  }
  if (!leases.ok()) {
    logger_->error("event=lease_renewal_failed node_id={} error=\"{}\"", self_.node_id,
                   std::string(leases.status().message()));
    return;
  }
  std::lock_guard<std::mutex> lock(takeover_mutex_);
  if (takeovers_stopped_) return;
  HandOver(db_->TakeExpiredJobs(params_.take_limit), "expired");
}

void NodeKeeper::ShareQueue() {
  const int idle = callbacks_.idle_workers ? callbacks_.idle_workers() : 0;
  if (idle <= 0) return;
  std::lock_guard<std::mutex> lock(takeover_mutex_);
  if (takeovers_stopped_) return;
  const auto waited_ms = static_cast<int64_t>(params_.share_after_seconds * 1000.0);
  HandOver(db_->TakeWaitingJobs(std::min(idle, params_.take_limit), waited_ms), "waiting");
}

void NodeKeeper::HandOver(const absl::StatusOr<std::vector<storage::JobRecord>>& jobs,
                          const char* how) {
  if (!jobs.ok()) {
    logger_->error("event=job_takeover_failed node_id={} jobs={} error=\"{}\"", self_.node_id, how,
                   std::string(jobs.status().message()));
    return;
  }
  for (const storage::JobRecord& job : *jobs) {
    logger_->info("event=job_taken_over job_id={} submap_id={} node_id={} jobs={}", job.job_id,
                  job.submap_id, self_.node_id, how);
    callbacks_.taken(job);
  }
}

void NodeKeeper::PassOnChanges(int wait_ms) {
  absl::StatusOr<std::vector<storage::AtlasDb::JobChange>> changes = db_->WaitJobChanges(wait_ms);
  if (!changes.ok()) {
    logger_->warn("event=job_listen_failed node_id={} error=\"{}\"", self_.node_id,
                  std::string(changes.status().message()));
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));  // then listen again
    return;
  }
  for (const storage::AtlasDb::JobChange& change : *changes) {
    if (change.owner_node == self_.node_id) continue;  // this node published it already
    absl::StatusOr<storage::JobRecord> job = db_->GetJob(change.job_id);
    if (job.ok()) callbacks_.changed(*job);  // a deleted job has nothing left to show
  }
}

}  // namespace atlas::server
