#include "atlas/server/hint_edges.h"

#include <Eigen/Geometry>

#include "atlas/server/edge_information.h"

namespace atlas::server {

bool IsGivenEdgeMethod(const std::string& method) {
  return method == kRelativeMethod || method == kOdometryMethod || method == kManualMethod;
}

std::vector<storage::EdgeRecord> OwnHintEdges(const std::vector<storage::SubmapRecord>& submaps,
                                              size_t index) {
  std::vector<storage::EdgeRecord> edges;
  const storage::SubmapRecord& submap = submaps[index];
  if (submap.hint_kind == storage::PoseHintKind::kRelative) {
    if (submap.hint_reference_id == submap.submap_id) return edges;
    bool reference_exists = false;
    for (const auto& other : submaps)
      reference_exists |= other.submap_id == submap.hint_reference_id;
    if (!reference_exists) return edges;
    storage::EdgeRecord edge;
    edge.from_submap_id = submap.hint_reference_id;
    edge.to_submap_id = submap.submap_id;
    edge.T_from_to = submap.hint_transform;
    edge.method = kRelativeMethod;
    edge.information = HeuristicInformation(kRelativeMethod);
    edges.push_back(edge);
  } else if (submap.hint_kind == storage::PoseHintKind::kOdometry) {
    for (size_t i = index; i-- > 0;) {
      const storage::SubmapRecord& previous = submaps[i];
      if (previous.robot_id != submap.robot_id ||
          previous.hint_kind != storage::PoseHintKind::kOdometry) {
        continue;
      }
      Eigen::Isometry3d T_odom_prev = Eigen::Isometry3d::Identity();
      Eigen::Isometry3d T_odom_new = Eigen::Isometry3d::Identity();
      T_odom_prev.matrix() = previous.hint_transform;
      T_odom_new.matrix() = submap.hint_transform;
      storage::EdgeRecord edge;
      edge.from_submap_id = previous.submap_id;
      edge.to_submap_id = submap.submap_id;
      edge.T_from_to = (T_odom_prev.inverse() * T_odom_new).matrix();
      edge.method = kOdometryMethod;
      edge.information = HeuristicInformation(kOdometryMethod);
      edges.push_back(edge);
      break;
    }
  }
  return edges;
}

int OdometrySuccessor(const std::vector<storage::SubmapRecord>& submaps, size_t index) {
  if (submaps[index].hint_kind != storage::PoseHintKind::kOdometry) return -1;
  for (size_t j = index + 1; j < submaps.size(); ++j) {
    if (submaps[j].robot_id == submaps[index].robot_id &&
        submaps[j].hint_kind == storage::PoseHintKind::kOdometry) {
      return static_cast<int>(j);
    }
  }
  return -1;
}

}  // namespace atlas::server
