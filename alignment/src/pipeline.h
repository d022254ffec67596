// What every alignment pipeline receives besides the two maps: deadline, cancel token, thread
// budget, progress; and how a stage says that it refuses. Private to the library.
// Thread safety: PipelineContext is read-only once built; every method may be called from
// several threads (Report() only if the progress callback allows it).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "atlas/alignment/aligner.h"

namespace atlas::alignment {

// Why a stage stopped the run, as the result will say it.
struct Refusal {
  AlignReason code = AlignReason::kNone;
  std::string message;
};

// A stage's outcome: nothing = go on to the next stage.
using StageOutcome = std::optional<Refusal>;

class PipelineContext {
 public:
  using Clock = std::chrono::steady_clock;

  // `progress` and `cancel` are not owned and may be null.
  PipelineContext(double time_budget_seconds, int threads, const ProgressCallback* progress,
                  const CancelToken* cancel = nullptr)
      : budget_seconds_(time_budget_seconds),
        threads_(threads < 1 ? 1 : threads),
        progress_(progress),
        cancel_(cancel),
        start_(Clock::now()) {}

  // The total thread budget of the call (always >= 1).
  int threads() const { return threads_; }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double RemainingSeconds() const { return budget_seconds_ - ElapsedSeconds(); }
  bool OutOfTime() const { return RemainingSeconds() <= 0.0; }
  bool Cancelled() const { return cancel_ != nullptr && cancel_->cancelled(); }
  // Polled between stages, hypotheses and iterations.
  bool ShouldStop() const { return Cancelled() || OutOfTime(); }
  // kCancelled, kOutOfTime, or kNone when the run may go on.
  AlignReason StopReason() const {
    if (Cancelled()) return AlignReason::kCancelled;
    if (OutOfTime()) return AlignReason::kOutOfTime;
    return AlignReason::kNone;
  }
  // The refusal for a run stopped during `stage`, or nothing when it may go on.
  StageOutcome StopRefusal(std::string_view stage) const;
  // The same as a status (CANCELLED, DEADLINE_EXCEEDED, or OK), for Prepare().
  absl::Status StopStatus(std::string_view stage) const;
  void Report(std::string_view stage, double fraction) const {
    if (progress_ != nullptr && *progress_) (*progress_)(stage, fraction);
  }
  const ProgressCallback* progress() const { return progress_; }
  const CancelToken* cancel() const { return cancel_; }

 private:
  double budget_seconds_;
  int threads_;
  const ProgressCallback* progress_;
  const CancelToken* cancel_;
  Clock::time_point start_;
};

// Moves a refusal into the result (success false, reason code and message).
void ApplyRefusal(Refusal refusal, AlignResult* result);

// Ends a pipeline run: a refusal goes into the result, otherwise the run succeeded and "done" is
// reported.
void FinishRun(StageOutcome outcome, const PipelineContext& context, AlignResult* result);

// Records the wall time of one stage into AlignResult::stage_seconds when it ends.
class StageTimer {
 public:
  StageTimer(AlignResult& result, std::string name)
      : result_(result), name_(std::move(name)), start_(PipelineContext::Clock::now()) {}
  ~StageTimer() { Stop(); }
  void Stop() {
    if (stopped_) return;
    stopped_ = true;
    result_.stage_seconds.emplace_back(
        name_, std::chrono::duration<double>(PipelineContext::Clock::now() - start_).count());
  }

 private:
  AlignResult& result_;
  std::string name_;
  PipelineContext::Clock::time_point start_;
  bool stopped_ = false;
};

}  // namespace atlas::alignment
