#include "pipeline.h"

namespace atlas::alignment {

std::string_view AlignReasonName(AlignReason reason) {
  switch (reason) {
    case AlignReason::kNone:
      return "none";
    case AlignReason::kInvalidInput:
      return "invalid_input";
    case AlignReason::kTooFewPoints:
      return "too_few_points";
    case AlignReason::kNoHypothesis:
      return "no_hypothesis";
    case AlignReason::kNoOverlap:
      return "no_overlap";
    case AlignReason::kAmbiguous:
      return "ambiguous";
    case AlignReason::kUnconstrained:
      return "unconstrained";
    case AlignReason::kOutOfTime:
      return "out_of_time";
    case AlignReason::kCancelled:
      return "cancelled";
    case AlignReason::kRefinementDiverged:
      return "refinement_diverged";
  }
  return "unknown";
}

StageOutcome PipelineContext::StopRefusal(std::string_view stage) const {
  switch (StopReason()) {
    case AlignReason::kCancelled:
      return Refusal{AlignReason::kCancelled, "cancelled during " + std::string(stage)};
    case AlignReason::kOutOfTime:
      return Refusal{AlignReason::kOutOfTime, "time budget exhausted during " + std::string(stage)};
    default:
      return std::nullopt;
  }
}

absl::Status PipelineContext::StopStatus(std::string_view stage) const {
  switch (StopReason()) {
    case AlignReason::kCancelled:
      return absl::CancelledError("cancelled during " + std::string(stage));
    case AlignReason::kOutOfTime:
      return absl::DeadlineExceededError("time budget exhausted during " + std::string(stage));
    default:
      return absl::OkStatus();
  }
}

void ApplyRefusal(Refusal refusal, AlignResult* result) {
  result->success = false;
  result->reason_code = refusal.code;
  result->reason = std::move(refusal.message);
}

void FinishRun(StageOutcome outcome, const PipelineContext& context, AlignResult* result) {
  if (outcome) {
    ApplyRefusal(std::move(*outcome), result);
    return;
  }
  result->success = true;
  context.Report("done", 1.0);
}

}  // namespace atlas::alignment
