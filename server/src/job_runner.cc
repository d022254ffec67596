#include "atlas/server/job_runner.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "atlas/server/given_edge.h"
#include "atlas/server/job_edges.h"
#include "atlas/server/submap_trees.h"

namespace atlas::server {
namespace {

bool MayRetryCommit(const absl::Status& status) {
  // ABORTED: a version aligned against changed; NOT_FOUND: a submap aligned against was deleted.
  return absl::IsAborted(status) || absl::IsNotFound(status);
}

}  // namespace

void JobRunner::Run(uint64_t job_id) {
  if (stopping_) return;  // stays queued in storage; the next start runs it
  std::unique_ptr<JobContext> context = Begin(job_id);
  if (!context) return;
  Finish(*context, Link(*context));
}

void JobRunner::Fail(uint64_t job_id, const std::string& stage, const std::string& reason) {
  services_.logger->warn("event=job_failed job_id={} stage=\"{}\" reason=\"{}\"", job_id, stage,
                         reason);
  (void)ReportJob(services_, job_id, storage::JobState::kFailed, stage, reason);
}

void JobRunner::FailUnexpected(uint64_t job_id, std::string_view what) noexcept {
  try {
    Fail(job_id, "internal error", absl::StrCat("internal error: ", std::string(what)));
  } catch (...) {
    // Nothing more can be done for this job; the pool logs that the task threw.
  }
}

std::unique_ptr<JobContext> JobRunner::Begin(uint64_t job_id) {
  auto job = services_.db.With([&](storage::AtlasDb& db) { return db.GetJob(job_id); });
  if (!job.ok()) {
    // Deleted with its submap meanwhile: nothing to do.
    services_.logger->info("event=job_gone job_id={} reason=\"{}\"", job_id,
                           std::string(job.status().message()));
    return nullptr;
  }
  if (job->state != storage::JobState::kQueued) return nullptr;
  if (!services_.node_id.empty() && job->owner_node != services_.node_id) {
    services_.logger->info("event=job_left job_id={} node_id={} reason=\"taken by node '{}'\"",
                           job_id, services_.node_id, job->owner_node);
    return nullptr;
  }
  services_.logger->info("event=job_start job_id={} submap_id={} version={}", job_id,
                         job->submap_id, job->version);
  if (!ReportJob(services_, job_id, storage::JobState::kRunning, "prepare", "").ok()) {
    return nullptr;
  }
  auto submap =
      services_.db.With([&](storage::AtlasDb& db) { return db.GetSubmap(job->submap_id); });
  if (!submap.ok()) {
    Fail(job_id, "prepare", absl::StrCat("submap lookup failed: ", submap.status().message()));
    return nullptr;
  }
  if (submap->version != job->version) {
    (void)ReportJob(services_, job_id, storage::JobState::kDone, "prepare",
                    absl::StrCat("superseded by version ", submap->version));
    return nullptr;
  }
  alignment::RunOptions options;
  options.threads = services_.limits.threads_per_alignment;
  options.time_budget_seconds = services_.limits.time_budget_seconds;
  options.cancel = &services_.cancel;
  auto prepared = services_.prepared.GetOrPrepare(
      *submap, services_.aligner,
      [&] { return LoadSubmapTree(services_.db, services_.trees, *submap); }, options);
  if (services_.cancel.cancelled()) {
    (void)ReportJob(services_, job_id, storage::JobState::kQueued, "prepare",
                    "requeued at shutdown");
    return nullptr;
  }
  if (!prepared.ok()) {
    Fail(job_id, "prepare", absl::StrCat("prepare: ", prepared.status().message()));
    return nullptr;
  }
  return std::make_unique<JobContext>(services_, *job, *submap, *prepared);
}

absl::Status JobRunner::Plan(JobContext& context, const std::optional<storage::EdgeRecord>& given,
                             PathOutcome& outcome) {
  ExpectLatest(context.submap(), outcome);
  if (context.job().kind == storage::JobKind::kRealign) {
    RemoveAlignmentEdges(context, outcome);
    return FullSearch(context, outcome);
  }
  RemoveOlderVersionEdges(context, outcome);
  if (context.submap().version > 1) {
    const std::string reference = given ? given->from_submap_id : std::string();
    if (auto status = RevalidateOlderVersionEdges(context, reference, outcome); !status.ok()) {
      return status;
    }
  }
  if (given) return RefineGivenEdge(context, *given, outcome);
  if (outcome.validated > 0) return absl::OkStatus();  // the old links hold: refinement sufficed
  absl::StatusOr<bool> refined = RefineFromRobotsPrevious(context, outcome);
  if (!refined.ok()) return refined.status();
  if (*refined) return absl::OkStatus();
  return FullSearch(context, outcome);
}

absl::StatusOr<std::string> JobRunner::Link(JobContext& context) {
  std::optional<storage::EdgeRecord> given;
  if (context.job().kind == storage::JobKind::kUpload) {
    auto stored = StoreGivenEdge(context);
    if (!stored.ok()) return stored.status();
    given = *stored;
  }
  for (int attempt = 1; attempt <= kCommitAttempts; ++attempt) {
    // Plan on the newest graph: on several nodes, another node may have written since.
    if (auto current = services_.view.Current(services_.db); !current.ok()) {
      return current.status();
    }
    PathOutcome outcome;
    if (auto status = Plan(context, given, outcome); !status.ok()) return status;
    ReplaceRepeatedEdges(context, outcome);
    context.Stage("commit");
    // The job ends done in the commit itself: a node that lost the job's lease writes nothing.
    outcome.commit.job_id = context.job().job_id;
    outcome.commit.job_reason = absl::StrJoin(outcome.summary, "; ");
    auto committed = CommitAndPublish(services_, outcome.commit);
    if (committed.ok()) return outcome.commit.job_reason;
    if (!MayRetryCommit(committed.status())) return committed.status();
    auto latest = services_.db.With(
        [&](storage::AtlasDb& db) { return db.GetSubmap(context.submap().submap_id); });
    if (latest.ok() && latest->version != context.submap().version) {
      return absl::StrCat("superseded by version ", latest->version, "; nothing written");
    }
    services_.logger->info("event=job_commit_retry job_id={} attempt={} reason=\"{}\"",
                           context.job().job_id, attempt,
                           std::string(committed.status().message()));
  }
  return absl::AbortedError(absl::StrCat("the atlas changed under each of ", kCommitAttempts,
                                         " attempts to commit; nothing written"));
}

void JobRunner::Finish(JobContext& context, const absl::StatusOr<std::string>& outcome) {
  const uint64_t job_id = context.job().job_id;
  if (absl::IsCancelled(outcome.status())) {
    services_.logger->info("event=job_requeued job_id={}", job_id);
    (void)ReportJob(services_, job_id, storage::JobState::kQueued, "requeued at shutdown", "");
    return;
  }
  if (!outcome.ok()) {
    Fail(job_id, "link", std::string(outcome.status().message()));
    return;
  }
  (void)ReportJob(services_, job_id, storage::JobState::kDone, "done", *outcome);
  services_.logger->info("event=job_done job_id={} submap_id={} outcome=\"{}\"", job_id,
                         context.submap().submap_id, *outcome);
}

}  // namespace atlas::server
