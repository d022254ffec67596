#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "atlas/server/candidates.h"
#include "atlas/server/job_edges.h"
#include "atlas/server/job_paths.h"

namespace atlas::server {
namespace {

CandidateSelection Candidates(JobContext& context) {
  PreparedCache& prepared = context.services().prepared;
  const std::string& method = context.aligner().params().method;
  return SelectCandidates(
      *context.Snapshot(), context.submap(), context.prepared().signature(),
      [&](const storage::SubmapRecord& other) {
        return prepared.Signature(other.submap_id, other.version, method);
      },
      static_cast<size_t>(context.services().limits.max_candidates));
}

std::string SearchSummary(const CandidateSelection& selection, size_t tried, size_t matched) {
  std::string summary =
      absl::StrCat("full search: ", matched, " of ", tried, " candidate(s) matched");
  if (tried < selection.chosen.size()) {
    absl::StrAppend(&summary, " (time budget spent before ", selection.chosen.size() - tried,
                    " more)");
  }
  if (selection.skipped_resolution > 0) {
    absl::StrAppend(&summary, "; ", selection.skipped_resolution, " skipped for their resolution");
  }
  if (selection.skipped_rejected > 0) {
    absl::StrAppend(&summary, "; ", selection.skipped_rejected, " skipped for a rejected edge");
  }
  if (matched == 0) absl::StrAppend(&summary, "; stays its own component until a later upload");
  return summary;
}

}  // namespace

void ExpectLatest(const storage::SubmapRecord& submap, PathOutcome& outcome) {
  for (const auto& [id, version] : outcome.commit.expect_latest) {
    if (id == submap.submap_id) return;
  }
  outcome.commit.expect_latest.emplace_back(submap.submap_id, submap.version);
}

absl::Status FullSearch(JobContext& context, PathOutcome& outcome) {
  const CandidateSelection selection = Candidates(context);
  const size_t total = selection.chosen.size();
  context.Stage(absl::StrCat("full search: ", total, " candidate(s)"));
  size_t tried = 0, matched = 0;
  for (const Candidate& candidate : selection.chosen) {
    if (context.RemainingSeconds() <= 0.0) break;
    const storage::SubmapRecord& other = candidate.submap;
    context.Stage(absl::StrCat("align ", tried + 1, "/", total, " against ", other.submap_id));
    absl::StatusOr<alignment::PreparedMap> scene = context.Prepare(other);
    if (context.cancelled()) return absl::CancelledError("server shutting down");
    ++tried;
    if (!scene.ok()) {
      context.services().logger->warn("event=candidate_unprepared submap_id={} error=\"{}\"",
                                      other.submap_id, std::string(scene.status().message()));
      continue;
    }
    const alignment::AlignResult result =
        context.aligner().Align(*scene, context.prepared(), context.PairOptions());
    // Cancelled mid-pair, or just after: either way the server is stopping; write nothing.
    if (result.reason_code == alignment::AlignReason::kCancelled || context.cancelled()) {
      return absl::CancelledError("server shutting down");
    }
    ExpectLatest(other, outcome);
    if (!result.success) continue;
    outcome.commit.insert.push_back(EdgeFromResult(result, other, context.submap(), result.method));
    ++matched;
  }
  outcome.validated += matched;
  outcome.summary.push_back(SearchSummary(selection, tried, matched));
  return absl::OkStatus();
}

}  // namespace atlas::server
