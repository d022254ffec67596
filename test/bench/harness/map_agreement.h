// How well what the server built agrees with the map the submaps were cut from: the error of a
// placed submap measured where its voxels are, and a voxel-by-voxel comparison of a merged region
// with the original map.
//
// Thread safety: free functions on values; safe to call concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <functional>

#include "atlas/alignment/frames.h"

namespace atlas::bench {

// True when a voxel within `voxels` voxels of p (the (2 voxels + 1)^3 neighbourhood, tree frame)
// is occupied in `tree`.
bool OccupiedNear(const octomap::OcTree& tree, const Eigen::Vector3d& p, int voxels = 1);

// Error of an estimated placement T_a_s against the true one, both mapping frame s into frame a.
struct PlacementError {
  double rotation_deg = 0.0;   // angle of the relative rotation, degrees
  double translation_m = 0.0;  // || T_est p - T_true p || at the point p given, metres
};
PlacementError PlacementErrorAt(const alignment::Transform& T_a_s_estimate,
                                const alignment::Transform& T_a_s_truth,
                                const Eigen::Vector3d& point_s);

// A merged map (frame m) against the original (frame o), through the true T_m_o, counting only
// voxels whose original-frame centre `counted` accepts (e.g. inside the cut boxes).
struct MapAgreement {
  size_t original_occupied = 0;  // occupied voxels of the original that were counted
  size_t recalled = 0;           // of those, occupied in the merged map within one voxel
  size_t merged_occupied = 0;    // occupied voxels of the merged map that were counted
  size_t on_free = 0;            // of those, where the original is free with no occupied voxel near

  double Recall() const;       // recalled / original_occupied
  double OnFreeShare() const;  // on_free / merged_occupied
};
MapAgreement CompareMaps(const octomap::OcTree& original, const octomap::OcTree& merged,
                         const alignment::Transform& T_merged_original,
                         const std::function<bool(const Eigen::Vector3d& p_original)>& counted);

}  // namespace atlas::bench
