// Re-expressing a pose's 6x6 information (AlignResult::information) for the inverse pose.
// Perturbation convention: (rx, ry, rz, tx, ty, tz), applied in the frame the pose maps into,
// rotation about the moved map's centroid.
//
// Thread safety: free functions, safe to call concurrently.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace atlas::alignment {

using Information6 = Eigen::Matrix<double, 6, 6>;

// H is the information of T_s_m with rotation about T_s_m * centroid_m (centroid_m in frame m).
// Returns the information of T_m_s = inverse(T_s_m) with rotation about T_m_s * centroid_s.
// A small perturbation (w, t) of T_s_m is the perturbation M (w, t) of T_m_s with
// M = [[-R^T, 0], [[d]x R^T, -R^T]], d = T_m_s centroid_s - centroid_m; so H' = M^-T H M^-1.
Information6 InvertPoseInformation(const Information6& H, const Eigen::Isometry3d& T_s_m,
                                   const Eigen::Vector3d& centroid_m,
                                   const Eigen::Vector3d& centroid_s);

}  // namespace atlas::alignment
