#include "pose_information.h"

#include <gtest/gtest.h>

#include <random>

namespace atlas::alignment {
namespace {

// x -> R(omega) (x - pivot) + pivot + t
Eigen::Isometry3d Perturbation(const Eigen::Matrix<double, 6, 1>& x, const Eigen::Vector3d& pivot) {
  Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d omega = x.head<3>();
  if (omega.norm() > 0) P.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).matrix();
  P.translation() = pivot - P.linear() * pivot + x.tail<3>();
  return P;
}

// The perturbation P with T_after = P * T_before, rotation about `pivot`.
Eigen::Matrix<double, 6, 1> PerturbationOf(const Eigen::Isometry3d& T_after,
                                           const Eigen::Isometry3d& T_before,
                                           const Eigen::Vector3d& pivot) {
  const Eigen::Isometry3d P = T_after * T_before.inverse();
  const Eigen::AngleAxisd aa(P.rotation());
  Eigen::Matrix<double, 6, 1> x;
  x.head<3>() = aa.angle() * aa.axis();
  x.tail<3>() = P * pivot - pivot;
  return x;
}

// The quadratic form of the information must be the same for one small motion seen from either
// side: x^T H x for the perturbation of T_s_m equals x'^T H' x' for that of T_m_s.
TEST(PoseInformationTest, InverseGivesTheSameQuadraticForm) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::Isometry3d T_s_m = Eigen::Isometry3d::Identity();
  T_s_m.linear() = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).matrix();
  T_s_m.translation() = Eigen::Vector3d(40, -12, 0.7);
  const Eigen::Vector3d centroid_m(3, 8, 1.2), centroid_s(-150, 210, 0.4);
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = normal(rng);
  const Information6 H = A * A.transpose();
  const Information6 H_inv = InvertPoseInformation(H, T_s_m, centroid_m, centroid_s);
  const Eigen::Isometry3d T_m_s = T_s_m.inverse();
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::Matrix<double, 6, 1> x_c;
    for (int i = 0; i < 6; ++i) x_c(i) = 1e-5 * normal(rng);
    const Eigen::Isometry3d T_m_s_moved = Perturbation(x_c, T_m_s * centroid_s) * T_m_s;
    const Eigen::Matrix<double, 6, 1> x =
        PerturbationOf(T_m_s_moved.inverse(), T_s_m, T_s_m * centroid_m);
    const double inner = x.dot(H * x), outer = x_c.dot(H_inv * x_c);
    EXPECT_NEAR(outer, inner, 1e-3 * inner) << "trial " << trial;
  }
}

}  // namespace
}  // namespace atlas::alignment
