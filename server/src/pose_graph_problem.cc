#include "atlas/server/pose_graph_problem.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

namespace atlas::server {
namespace {

constexpr double kRadiansToDegrees = 180.0 / M_PI;

// Ceres stores a rotation as (w, x, y, z).
struct NodeBlock {
  double q[4];
  double t[3];
};

NodeBlock ToBlock(const alignment::Transform& T) {
  const Eigen::Quaterniond q(T.rotation());
  return {{q.w(), q.x(), q.y(), q.z()},
          {T.translation().x(), T.translation().y(), T.translation().z()}};
}

alignment::Transform FromBlock(const NodeBlock& block) {
  const Eigen::Quaterniond q(block.q[0], block.q[1], block.q[2], block.q[3]);
  alignment::Transform T = alignment::Transform::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(block.t[0], block.t[1], block.t[2]);
  return T;
}

// r = L (w; t): the estimated T_from_to = T_c_from^-1 T_c_to against the stored one, as the
// correction D = estimated * stored^-1 in the from frame; w = D's rotation vector, t = how far D
// moves the to-submap's box centre.
class EdgeCost {
 public:
  explicit EdgeCost(const PoseGraphEdge& edge) : edge_(edge) {
    const Eigen::Quaterniond q(Eigen::Matrix3d(edge.T_from_to.topLeftCorner<3, 3>()));
    stored_inverse_q_[0] = q.w();
    for (int i = 0; i < 3; ++i) stored_inverse_q_[i + 1] = -q.coeffs()[i];
    const Eigen::Vector3d stored_t = edge.T_from_to.topRightCorner<3, 1>();
    const Eigen::Vector3d centre = edge.T_from_to.topLeftCorner<3, 3>() * edge.centre_to + stored_t;
    for (int i = 0; i < 3; ++i) {
      stored_t_[i] = stored_t[i];
      centre_from_[i] = centre[i];
    }
  }

  template <typename T>
  bool operator()(const T* q_from, const T* t_from, const T* q_to, const T* t_to, T* out) const {
    // estimated = T_c_from^-1 T_c_to
    const T q_from_inv[4] = {q_from[0], -q_from[1], -q_from[2], -q_from[3]};
    T q_est[4], t_diff[3], t_est[3];
    ceres::QuaternionProduct(q_from_inv, q_to, q_est);
    for (int i = 0; i < 3; ++i) t_diff[i] = t_to[i] - t_from[i];
    ceres::QuaternionRotatePoint(q_from_inv, t_diff, t_est);
    // D = estimated * stored^-1: rotation q_est * q_stored^-1; D(p) = R_D (p - t_stored) + t_est
    const T q_stored_inv[4] = {T(stored_inverse_q_[0]), T(stored_inverse_q_[1]),
                               T(stored_inverse_q_[2]), T(stored_inverse_q_[3])};
    T q_d[4];
    ceres::QuaternionProduct(q_est, q_stored_inv, q_d);
    T residual[6];
    ceres::QuaternionToAngleAxis(q_d, residual);
    T arm[3], moved[3];
    for (int i = 0; i < 3; ++i) arm[i] = T(centre_from_[i]) - T(stored_t_[i]);
    ceres::QuaternionRotatePoint(q_d, arm, moved);
    for (int i = 0; i < 3; ++i) residual[3 + i] = moved[i] + t_est[i] - T(centre_from_[i]);
    for (int row = 0; row < 6; ++row) {
      out[row] = T(0);
      for (int col = row; col < 6; ++col)
        out[row] += edge_.sqrt_information(row, col) * residual[col];
    }
    return true;
  }

  Eigen::Matrix<double, 6, 1> Raw(const alignment::Transform& T_c_from,
                                  const alignment::Transform& T_c_to) const {
    const NodeBlock from = ToBlock(T_c_from), to = ToBlock(T_c_to);
    PoseGraphEdge identity = edge_;
    identity.sqrt_information.setIdentity();
    const EdgeCost unweighted(identity);
    Eigen::Matrix<double, 6, 1> r;
    unweighted(from.q, from.t, to.q, to.t, r.data());
    return r;
  }

 private:
  PoseGraphEdge edge_;
  double stored_inverse_q_[4];
  double stored_t_[3];
  double centre_from_[3];
};

class StopCallback : public ceres::IterationCallback {
 public:
  explicit StopCallback(const std::function<bool()>& stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (stop_ && stop_()) {
      cancelled = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool cancelled = false;

 private:
  const std::function<bool()>& stop_;
};

void AddEdges(ceres::Problem& problem, std::vector<NodeBlock>& blocks,
              const std::vector<const PoseGraphEdge*>& edges, double robust_scale) {
  for (const PoseGraphEdge* edge : edges) {
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost(*edge));
    ceres::LossFunction* loss = robust_scale > 0 ? new ceres::CauchyLoss(robust_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, blocks[edge->from].q, blocks[edge->from].t,
                             blocks[edge->to].q, blocks[edge->to].t);
  }
}

}  // namespace

EdgeResidual ResidualOf(const PoseGraphEdge& edge, const alignment::Transform& T_c_from,
                        const alignment::Transform& T_c_to) {
  const Eigen::Matrix<double, 6, 1> raw = EdgeCost(edge).Raw(T_c_from, T_c_to);
  EdgeResidual residual;
  residual.whitened = edge.sqrt_information.triangularView<Eigen::Upper>() * raw;
  residual.rotation_deg = raw.head<3>().norm() * kRadiansToDegrees;
  residual.translation_m = raw.tail<3>().norm();
  return residual;
}

SolveReport SolvePoseGraph(std::vector<alignment::Transform>& poses, size_t fixed,
                           const std::vector<const PoseGraphEdge*>& edges, int max_iterations,
                           double robust_scale, const std::function<bool()>& stop) {
  std::vector<NodeBlock> blocks;
  blocks.reserve(poses.size());
  for (const alignment::Transform& T : poses) blocks.push_back(ToBlock(T));
  ceres::Problem problem;
  AddEdges(problem, blocks, edges, robust_scale);
  for (NodeBlock& block : blocks) {
    if (!problem.HasParameterBlock(block.q)) continue;
    problem.SetManifold(block.q, new ceres::QuaternionManifold);
  }
  if (problem.HasParameterBlock(blocks[fixed].q)) {
    problem.SetParameterBlockConstant(blocks[fixed].q);
    problem.SetParameterBlockConstant(blocks[fixed].t);
  }
  StopCallback callback(stop);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = FromBlock(blocks[i]);
  return {static_cast<int>(summary.iterations.size()), callback.cancelled};
}

}  // namespace atlas::server
