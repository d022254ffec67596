// One component's poses and edges as a robust least-squares problem (Ceres, SE(3) as a unit
// quaternion and a translation per submap), and the residual of one edge. The residual is
// defined in pose_graph_optimizer.h.
//
// Thread safety: free functions over values; thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "atlas/alignment/frames.h"

namespace atlas::server {

struct PoseGraphEdge {
  size_t from = 0;  // node index
  size_t to = 0;    // node index
  Eigen::Matrix4d T_from_to = Eigen::Matrix4d::Identity();
  Eigen::Matrix<double, 6, 6> sqrt_information = Eigen::Matrix<double, 6, 6>::Identity();  // L
  Eigen::Vector3d centre_to = Eigen::Vector3d::Zero();  // the to-submap's box centre, to frame
};

struct EdgeResidual {
  Eigen::Matrix<double, 6, 1> whitened = Eigen::Matrix<double, 6, 1>::Zero();  // L (w; t)
  double rotation_deg = 0.0;                                                   // |w|
  double translation_m = 0.0;                                                  // |t|
};

EdgeResidual ResidualOf(const PoseGraphEdge& edge, const alignment::Transform& T_c_from,
                        const alignment::Transform& T_c_to);

struct SolveReport {
  int iterations = 0;
  bool cancelled = false;
};

// Moves `poses` (T_component_node per node) to the Cauchy-robust optimum of `edges` (plain
// least squares when robust_scale <= 0), with poses[fixed] held still. `stop` (optional) is asked
// every iteration.
SolveReport SolvePoseGraph(std::vector<alignment::Transform>& poses, size_t fixed,
                           const std::vector<const PoseGraphEdge*>& edges, int max_iterations,
                           double robust_scale, const std::function<bool()>& stop);

}  // namespace atlas::server
