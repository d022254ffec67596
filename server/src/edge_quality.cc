#include "atlas/server/edge_quality.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <tuple>

namespace atlas::server {
namespace {

EdgeTier TierOf(const storage::EdgeRecord& edge) {
  if (edge.pinned || edge.method == kManualMethod) return EdgeTier::kAdmin;
  if (edge.status == storage::EdgeStatus::kUnverified) return EdgeTier::kUnverified;
  if (IsGivenEdgeMethod(edge.method)) return EdgeTier::kGiven;
  return EdgeTier::kValidated;
}

double VerificationOf(const storage::EdgeRecord& edge) {
  const auto it = edge.scores.find(kVerificationScoreKey);
  if (it == edge.scores.end() || !std::isfinite(it->second)) return 0.0;
  return std::clamp(it->second, 0.0, kMaxVerificationScore);
}

double WeakestTranslationalInformation(const storage::Information6d& information) {
  const Eigen::Matrix3d translational = information.bottomRightCorner<3, 3>();
  if (!translational.allFinite() || translational.isZero()) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(translational,
                                                              Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) return 0.0;
  return std::max(0.0, solver.eigenvalues()(0));  // ascending order
}

}  // namespace

bool operator<(const EdgeQuality& a, const EdgeQuality& b) {
  return std::make_tuple(a.tier, a.verification, a.information) <
         std::make_tuple(b.tier, b.verification, b.information);
}

EdgeQuality QualityOf(const storage::EdgeRecord& edge) {
  EdgeQuality quality;
  quality.tier = TierOf(edge);
  quality.verification = VerificationOf(edge);
  quality.information = WeakestTranslationalInformation(edge.information);
  return quality;
}

}  // namespace atlas::server
