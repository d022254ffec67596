#include <Eigen/Geometry>

#include "absl/strings/str_cat.h"
#include "atlas/server/conversions.h"
#include "atlas/server/hint_edges.h"
#include "atlas/server/job_edges.h"
#include "atlas/server/job_paths.h"

namespace atlas::server {
namespace {

std::string RefinedMethod(const JobContext& context) {
  return absl::StrCat(kRefinePrefix, context.aligner().params().method);
}

// The latest stored version of `submap_id` as the published graph knows it.
const storage::SubmapRecord* Latest(const GraphModel& graph, const std::string& submap_id) {
  const GraphModel::Node* node = graph.FindNode(submap_id);
  return node != nullptr ? &node->submap : nullptr;
}

// T_robot_submap under the assumption that a robot's submaps share its map frame: the odometry
// pose when the submap has one, else the identity.
Eigen::Isometry3d RobotPose(const storage::SubmapRecord& submap) {
  Eigen::Isometry3d T_robot_submap = Eigen::Isometry3d::Identity();
  if (submap.hint_kind == storage::PoseHintKind::kOdometry) {
    T_robot_submap.matrix() = submap.hint_transform;
  }
  return T_robot_submap;
}

}  // namespace

absl::StatusOr<alignment::AlignResult> RefinePair(JobContext& context,
                                                  const storage::SubmapRecord& from,
                                                  const storage::SubmapRecord& to,
                                                  const Eigen::Matrix4d& T_guess_from_to) {
  const bool from_is_own = from.submap_id == context.submap().submap_id;
  absl::StatusOr<alignment::PreparedMap> other = context.Prepare(from_is_own ? to : from);
  if (context.cancelled()) return absl::CancelledError("server shutting down");
  if (!other.ok()) return other.status();
  const alignment::PreparedMap& scene = from_is_own ? context.prepared() : *other;
  const alignment::PreparedMap& model = from_is_own ? *other : context.prepared();
  alignment::AlignResult result = context.aligner().Refine(
      scene, model, TransformFromMatrix(T_guess_from_to), context.PairOptions());
  if (result.reason_code == alignment::AlignReason::kCancelled || context.cancelled()) {
    return absl::CancelledError("server shutting down");
  }
  return result;
}

absl::Status RefineGivenEdge(JobContext& context, const storage::EdgeRecord& given,
                             PathOutcome& outcome) {
  const std::shared_ptr<const GraphModel> graph = context.Snapshot();
  const storage::SubmapRecord* from = Latest(*graph, given.from_submap_id);
  const std::string stage = absl::StrCat("refine given pose against ", given.from_submap_id);
  if (from == nullptr) return absl::NotFoundError(absl::StrCat(given.from_submap_id, " is gone"));
  context.Stage(stage);
  auto result = RefinePair(context, *from, context.submap(), given.T_from_to);
  if (!result.ok()) return result.status();
  ExpectLatest(*from, outcome);
  if (result->success) {
    outcome.commit.insert.push_back(
        EdgeFromResult(*result, *from, context.submap(), RefinedMethod(context)));
    outcome.commit.status_changes.push_back({given.edge_id, storage::EdgeStatus::kSuperseded,
                                             static_cast<int>(outcome.commit.insert.size()) - 1});
    ++outcome.validated;
    outcome.summary.push_back(
        absl::StrCat(stage, ": validated; edge ", given.edge_id, " superseded by the refinement"));
  } else {
    outcome.commit.status_changes.push_back({given.edge_id, storage::EdgeStatus::kUnverified, -1});
    outcome.summary.push_back(absl::StrCat(stage, ": refused (", RefusalText(*result), "); edge ",
                                           given.edge_id, " kept as unverified"));
  }
  return absl::OkStatus();
}

absl::StatusOr<bool> RefineFromRobotsPrevious(JobContext& context, PathOutcome& outcome) {
  const std::shared_ptr<const GraphModel> graph = context.Snapshot();
  const storage::SubmapRecord& submap = context.submap();
  const storage::SubmapRecord* previous = nullptr;
  for (auto it = graph->nodes.rbegin(); it != graph->nodes.rend() && previous == nullptr; ++it) {
    if (it->submap.robot_id != submap.robot_id || it->submap.submap_id == submap.submap_id) {
      continue;
    }
    const GraphModel::ComponentInfo* component = graph->FindComponent(it->component_id);
    if (component != nullptr && component->submap_ids.size() > 1) previous = &it->submap;
  }
  if (previous == nullptr) return false;
  const std::string stage = absl::StrCat("refine from ", previous->submap_id);
  context.Stage(stage);
  const Eigen::Isometry3d T_previous_submap = RobotPose(*previous).inverse() * RobotPose(submap);
  auto result = RefinePair(context, *previous, submap, T_previous_submap.matrix());
  if (!result.ok()) return result.status();
  ExpectLatest(*previous, outcome);
  if (!result->success) {
    outcome.summary.push_back(absl::StrCat(stage, ": refused (", RefusalText(*result), ")"));
    return false;
  }
  outcome.commit.insert.push_back(
      EdgeFromResult(*result, *previous, submap, RefinedMethod(context)));
  ++outcome.validated;
  outcome.summary.push_back(absl::StrCat(stage, ": validated"));
  return true;
}

}  // namespace atlas::server
