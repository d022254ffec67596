#include "absl/strings/str_cat.h"
#include "atlas/server/conversions.h"
#include "atlas/server/hint_edges.h"
#include "atlas/server/job_edges.h"
#include "atlas/server/job_paths.h"

namespace atlas::server {
namespace {

// The older-version edges worth refining: usable, not pinned, not the submap's own hint edge
// (the new version brings its own hint), not to `skip_other_end`.
std::vector<storage::EdgeRecord> EdgesToRevalidate(const GraphModel& graph,
                                                   const storage::SubmapRecord& submap,
                                                   const std::string& skip_other_end) {
  std::vector<storage::EdgeRecord> edges;
  for (const storage::EdgeRecord& edge : graph.edges) {
    const bool is_from = edge.from_submap_id == submap.submap_id;
    const bool is_to = edge.to_submap_id == submap.submap_id;
    if (!is_from && !is_to) continue;
    const uint32_t own_version = is_from ? edge.from_version : edge.to_version;
    if (own_version >= submap.version || edge.pinned || !storage::IsUsable(edge.status)) continue;
    const bool own_hint =
        is_to && (edge.method == kRelativeMethod || edge.method == kOdometryMethod);
    const std::string& other = is_from ? edge.to_submap_id : edge.from_submap_id;
    if (own_hint || other == skip_other_end || graph.FindNode(other) == nullptr) continue;
    edges.push_back(edge);
  }
  return edges;
}

}  // namespace

absl::Status RevalidateOlderVersionEdges(JobContext& context, const std::string& skip_other_end,
                                         PathOutcome& outcome) {
  const std::shared_ptr<const GraphModel> graph = context.Snapshot();
  const storage::SubmapRecord& submap = context.submap();
  const std::vector<storage::EdgeRecord> edges = EdgesToRevalidate(*graph, submap, skip_other_end);
  if (edges.empty()) return absl::OkStatus();
  size_t validated = 0;
  for (size_t i = 0; i < edges.size(); ++i) {
    const storage::EdgeRecord& old = edges[i];
    const bool is_from = old.from_submap_id == submap.submap_id;
    const storage::SubmapRecord& other =
        graph->FindNode(is_from ? old.to_submap_id : old.from_submap_id)->submap;
    context.Stage(
        absl::StrCat("revalidate ", i + 1, "/", edges.size(), " against ", other.submap_id));
    const storage::SubmapRecord& from = is_from ? submap : other;
    const storage::SubmapRecord& to = is_from ? other : submap;
    auto result = RefinePair(context, from, to, old.T_from_to);
    if (!result.ok()) return result.status();
    ExpectLatest(other, outcome);
    if (result->success) {
      outcome.commit.insert.push_back(EdgeFromResult(
          *result, from, to, absl::StrCat(kRefinePrefix, context.aligner().params().method)));
      ++validated;
    } else if (IsGivenEdgeMethod(old.method)) {
      storage::EdgeRecord kept = old;  // the robot's or admin's word stays, flagged
      kept.from_version = from.version;
      kept.to_version = to.version;
      kept.status = storage::EdgeStatus::kUnverified;
      kept.edge_id = 0;
      kept.superseded_by = 0;
      kept.created_unix_ms = 0;
      outcome.commit.insert.push_back(kept);
    }
  }
  outcome.validated += validated;
  outcome.summary.push_back(absl::StrCat("revalidated ", validated, " of ", edges.size(),
                                         " edge(s) of the older version"));
  return absl::OkStatus();
}

}  // namespace atlas::server
