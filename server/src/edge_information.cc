#include "atlas/server/edge_information.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "atlas/server/edge_quality.h"
#include "atlas/server/hint_edges.h"

namespace atlas::server {
namespace {

constexpr double kDegree = M_PI / 180.0;
// How much less than the floor an edge may be trusted in its weakest direction.
constexpr double kMaxSigmaOverFloor = 1000.0;
// An unverified edge's sigmas are this many times its information's.
constexpr double kUnverifiedSigmaScale = 3.0;

storage::Information6d FromSigmas(double rotation_sigma_rad, double translation_sigma_m) {
  storage::Information6d information = storage::Information6d::Zero();
  information.diagonal().head<3>().setConstant(1.0 / (rotation_sigma_rad * rotation_sigma_rad));
  information.diagonal().tail<3>().setConstant(1.0 / (translation_sigma_m * translation_sigma_m));
  return information;
}

}  // namespace

storage::Information6d HeuristicInformation(const std::string& method, double verification_score) {
  if (method == kManualMethod) return FromSigmas(0.2 * kDegree, 0.02);
  if (method == kRelativeMethod) return FromSigmas(1.0 * kDegree, 0.10);
  if (method == kOdometryMethod) return FromSigmas(2.0 * kDegree, 0.20);
  const double share = std::clamp(verification_score / kMaxVerificationScore, 0.1, 1.0);
  return FromSigmas(0.5 * kDegree / share, 0.05 / share);
}

storage::Information6d InformationOf(const storage::EdgeRecord& edge) {
  if (!edge.information.isZero() && edge.information.allFinite()) return edge.information;
  const auto score = edge.scores.find(kVerificationScoreKey);
  return HeuristicInformation(edge.method,
                              score == edge.scores.end() ? kMaxVerificationScore : score->second);
}

storage::Information6d ConditionedInformation(const storage::EdgeRecord& edge,
                                              double min_rotation_sigma_rad,
                                              double min_translation_sigma_m) {
  // In units of the floor sigmas the bounds are eigenvalues 1 (the floor) and 1 / 1000^2.
  Eigen::Matrix<double, 6, 1> floor;
  floor << Eigen::Vector3d::Constant(min_rotation_sigma_rad),
      Eigen::Vector3d::Constant(min_translation_sigma_m);
  const Eigen::DiagonalMatrix<double, 6> to_units(floor);
  const storage::Information6d unitless = to_units * InformationOf(edge) * to_units;
  const Eigen::SelfAdjointEigenSolver<storage::Information6d> eig(
      0.5 * (unitless + unitless.transpose()));
  const double min_eigenvalue = 1.0 / (kMaxSigmaOverFloor * kMaxSigmaOverFloor);
  const Eigen::Matrix<double, 6, 1> clamped =
      eig.eigenvalues().cwiseMax(min_eigenvalue).cwiseMin(1.0);
  storage::Information6d conditioned =
      eig.eigenvectors() * clamped.asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::DiagonalMatrix<double, 6> from_units(floor.cwiseInverse());
  conditioned = from_units * conditioned * from_units;
  if (edge.status == storage::EdgeStatus::kUnverified) {
    conditioned /= kUnverifiedSigmaScale * kUnverifiedSigmaScale;
  }
  return 0.5 * (conditioned + conditioned.transpose());
}

}  // namespace atlas::server
