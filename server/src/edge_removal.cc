#include <set>

#include "atlas/server/hint_edges.h"
#include "atlas/server/job_edges.h"
#include "atlas/server/job_paths.h"

namespace atlas::server {
namespace {

// The version of `submap_id`'s end of the edge (0 when the edge does not touch it).
uint32_t VersionAtEnd(const storage::EdgeRecord& edge, const std::string& submap_id) {
  if (edge.from_submap_id == submap_id) return edge.from_version;
  if (edge.to_submap_id == submap_id) return edge.to_version;
  return 0;
}

void Remove(const storage::EdgeRecord& edge, PathOutcome& outcome) {
  for (int64_t id : outcome.commit.remove) {
    if (id == edge.edge_id) return;
  }
  outcome.commit.remove.push_back(edge.edge_id);
}

}  // namespace

void ReplaceRepeatedEdges(JobContext& context, PathOutcome& outcome) {
  std::set<int64_t> changed;
  for (const auto& change : outcome.commit.status_changes) changed.insert(change.edge_id);
  for (const storage::EdgeRecord& edge : context.Snapshot()->edges) {
    if (edge.pinned || edge.status == storage::EdgeStatus::kRejected) continue;
    if (changed.count(edge.edge_id) > 0) continue;
    for (const storage::EdgeRecord& inserted : outcome.commit.insert) {
      if (SameEnds(edge, inserted) && edge.method == inserted.method) Remove(edge, outcome);
    }
  }
}

void RemoveOlderVersionEdges(JobContext& context, PathOutcome& outcome) {
  const storage::SubmapRecord& submap = context.submap();
  for (const storage::EdgeRecord& edge : context.Snapshot()->edges) {
    const uint32_t version = VersionAtEnd(edge, submap.submap_id);
    if (version == 0 || version >= submap.version) continue;
    if (edge.pinned || edge.status == storage::EdgeStatus::kRejected) continue;
    Remove(edge, outcome);
  }
}

void RemoveAlignmentEdges(JobContext& context, PathOutcome& outcome) {
  const std::shared_ptr<const GraphModel> graph = context.Snapshot();
  std::set<int64_t> standing_for_given;  // refinements that superseded a given edge
  for (const storage::EdgeRecord& edge : graph->edges) {
    if (edge.status == storage::EdgeStatus::kSuperseded) {
      standing_for_given.insert(edge.superseded_by);
    }
  }
  const std::string& submap_id = context.submap().submap_id;
  for (const storage::EdgeRecord& edge : graph->edges) {
    if (VersionAtEnd(edge, submap_id) == 0 || edge.pinned) continue;
    if (IsGivenEdgeMethod(edge.method) || edge.status == storage::EdgeStatus::kRejected) continue;
    if (standing_for_given.count(edge.edge_id) > 0) continue;
    Remove(edge, outcome);
  }
}

}  // namespace atlas::server
