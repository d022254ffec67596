#include "atlas/server/job_edges.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "atlas/server/edge_quality.h"

namespace atlas::server {

storage::EdgeRecord EdgeFromResult(const alignment::AlignResult& result,
                                   const storage::SubmapRecord& from,
                                   const storage::SubmapRecord& to, const std::string& method) {
  storage::EdgeRecord edge;
  edge.from_submap_id = from.submap_id;
  edge.from_version = from.version;
  edge.to_submap_id = to.submap_id;
  edge.to_version = to.version;
  edge.T_from_to = result.T_scene_model;
  edge.information = result.information;
  edge.method = method;
  edge.scores = result.scores;
  edge.scores[kVerificationScoreKey] = result.verification_score;
  edge.scores["overlap"] = result.overlap;
  edge.scores["runner_up_score"] = result.runner_up_score;
  edge.scores["seconds"] = result.total_seconds;
  edge.status = storage::EdgeStatus::kAccepted;
  return edge;
}

bool SameEnds(const storage::EdgeRecord& a, const storage::EdgeRecord& b) {
  return a.from_submap_id == b.from_submap_id && a.from_version == b.from_version &&
         a.to_submap_id == b.to_submap_id && a.to_version == b.to_version;
}

std::string RefusalText(const alignment::AlignResult& result) {
  return absl::StrCat(std::string(alignment::AlignReasonName(result.reason_code)), ": ",
                      result.reason);
}

absl::StatusOr<std::vector<storage::EdgeRecord>> CommitAndPublish(
    JobServices& services, const storage::AtlasDb::EdgeCommit& commit) {
  return services.db.With(
      [&](storage::AtlasDb& db) -> absl::StatusOr<std::vector<storage::EdgeRecord>> {
        auto inserted = db.CommitEdges(commit);
        if (!inserted.ok()) return inserted.status();
        if (auto refreshed = services.view.Refresh(db); !refreshed.ok()) {
          services.logger->error("event=graph_refresh_failed error=\"{}\"",
                                 std::string(refreshed.message()));
        }
        return inserted;
      });
}

}  // namespace atlas::server
