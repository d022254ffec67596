#include "pose_information.h"

#include <Eigen/LU>

namespace atlas::alignment {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

Information6 InvertPoseInformation(const Information6& H, const Eigen::Isometry3d& T_s_m,
                                   const Eigen::Vector3d& centroid_m,
                                   const Eigen::Vector3d& centroid_s) {
  const Eigen::Matrix3d Rt = T_s_m.rotation().transpose();
  const Eigen::Vector3d d = T_s_m.inverse() * centroid_s - centroid_m;
  Information6 M = Information6::Zero();
  M.topLeftCorner<3, 3>() = -Rt;
  M.bottomLeftCorner<3, 3>() = Skew(d) * Rt;
  M.bottomRightCorner<3, 3>() = -Rt;
  const Information6 M_inv = M.inverse();
  const Information6 out = M_inv.transpose() * H * M_inv;
  return 0.5 * (out + out.transpose());
}

}  // namespace atlas::alignment
