#include "atlas/server/given_edge.h"

#include "absl/strings/str_cat.h"
#include "atlas/server/hint_edges.h"
#include "atlas/server/job_edges.h"

namespace atlas::server {
namespace {

// The hint edge of `submap` among the stored submaps, with both versions filled in.
std::optional<storage::EdgeRecord> HintEdgeOf(const std::vector<storage::SubmapRecord>& submaps,
                                              const storage::SubmapRecord& submap) {
  for (size_t i = 0; i < submaps.size(); ++i) {
    if (submaps[i].submap_id != submap.submap_id) continue;
    std::vector<storage::EdgeRecord> edges = OwnHintEdges(submaps, i);
    if (edges.empty()) return std::nullopt;
    storage::EdgeRecord edge = edges.front();
    for (const storage::SubmapRecord& other : submaps) {
      if (other.submap_id == edge.from_submap_id) edge.from_version = other.version;
    }
    edge.to_version = submap.version;
    return edge;
  }
  return std::nullopt;
}

std::string LinkStage(const storage::EdgeRecord& edge) {
  return edge.method == kRelativeMethod
             ? absl::StrCat("link: relative to ", edge.from_submap_id)
             : absl::StrCat("link: odometry after ", edge.from_submap_id);
}

}  // namespace

absl::StatusOr<std::optional<storage::EdgeRecord>> StoreGivenEdge(JobContext& context) {
  if (context.submap().hint_kind == storage::PoseHintKind::kUnknown) return std::nullopt;
  auto submaps =
      context.services().db.With([](storage::AtlasDb& db) { return db.ListLatestSubmaps(); });
  if (!submaps.ok()) return submaps.status();
  std::optional<storage::EdgeRecord> edge = HintEdgeOf(*submaps, context.submap());
  if (!edge) return std::nullopt;
  // A job run again (after a crash) finds the edge it stored the first time.
  for (const storage::EdgeRecord& stored : context.Snapshot()->edges) {
    if (SameEnds(stored, *edge) && stored.method == edge->method) return stored;
  }
  context.Stage(LinkStage(*edge));
  storage::AtlasDb::EdgeCommit commit;
  commit.expect_latest = {{edge->from_submap_id, edge->from_version},
                          {edge->to_submap_id, edge->to_version}};
  commit.insert = {*edge};
  auto inserted = CommitAndPublish(context.services(), commit);
  if (!inserted.ok()) return inserted.status();
  return inserted->front();
}

}  // namespace atlas::server
