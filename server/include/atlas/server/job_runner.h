// Runs one job for one submap version, reporting each stage to storage (so a restart sees it)
// and to watchers. Stages, in order:
//   "prepare"                        the stored version is decoded and prepared for alignment;
//   "link: relative to R" /          the edge the robot's pose hint gives is stored at once
//   "link: odometry after P"         (usable before any alignment);
//   "revalidate 1/2 against X"       a new version: the older version's edges refined anew;
//   "refine given pose against R"    the hint's edge refined and verified;
//   "refine from P"                  unknown pose of a robot already linked: its newest linked
//                                    submap P is the guess;
//   "full search: 7 candidate(s)",   otherwise (or when that refinement failed), one stage per
//   "align 3/7 against kitchen-2"    candidate pair;
//   "commit"                         the job's edges are written in one serialised step that
//                                    re-checks every version aligned against (a change
//                                    meanwhile re-runs the job's alignment, at most
//                                    kCommitAttempts times), ends the job done in the same
//                                    step (on several nodes only while this node holds the
//                                    job's lease: a job taken over never commits twice) and
//                                    publishes the new graph.
// An upload job of a new version replaces the edges of the older versions by those that
// revalidate; a realign job replaces the submap's own non-pinned alignment edges by what a new
// full search finds. Refined edges carry the method "refine:<method>".
// Outcomes: done with a summary of the paths taken; "superseded by version N" when a newer
// version arrived; failed with the reason; queued again when the server stopped it (a job not
// started stays queued; a running alignment is cancelled once the shutdown grace is over).
//
// Thread safety: thread-safe; Run() is called from the worker threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "atlas/server/job_context.h"
#include "atlas/server/job_paths.h"

namespace atlas::server {

class JobRunner {
 public:
  static constexpr int kCommitAttempts = 3;

  JobRunner(JobServices services, const std::atomic<bool>& stopping)
      : services_(std::move(services)), stopping_(stopping) {}

  void Run(uint64_t job_id);
  // Ends a job whose task threw: failed with `what`, logged. Never throws.
  void FailUnexpected(uint64_t job_id, std::string_view what) noexcept;

 private:
  // The job's context, or nullptr when there is nothing to run (already reported).
  std::unique_ptr<JobContext> Begin(uint64_t job_id);
  // Links the submap: the paths for its job kind and hint, committed; the job's reason.
  absl::StatusOr<std::string> Link(JobContext& context);
  // The paths for the job: realign = full search; upload = revalidation of an older version's
  // edges, then the given edge's refinement, or the robot's previous submap as the guess, or
  // the full search.
  absl::Status Plan(JobContext& context, const std::optional<storage::EdgeRecord>& given,
                    PathOutcome& outcome);
  void Finish(JobContext& context, const absl::StatusOr<std::string>& outcome);
  void Fail(uint64_t job_id, const std::string& stage, const std::string& reason);

  JobServices services_;
  const std::atomic<bool>& stopping_;
};

}  // namespace atlas::server
