#include "map_agreement.h"

#include "bench_metrics.h"
#include "bench_octree_io.h"

namespace atlas::bench {

bool OccupiedNear(const octomap::OcTree& tree, const Eigen::Vector3d& p, int voxels) {
  const double res = tree.getResolution();
  for (int dx = -voxels; dx <= voxels; ++dx) {
    for (int dy = -voxels; dy <= voxels; ++dy) {
      for (int dz = -voxels; dz <= voxels; ++dz) {
        const octomap::OcTreeNode* node =
            tree.search(p.x() + dx * res, p.y() + dy * res, p.z() + dz * res);
        if (node != nullptr && tree.isNodeOccupied(node)) return true;
      }
    }
  }
  return false;
}

PlacementError PlacementErrorAt(const alignment::Transform& T_a_s_estimate,
                                const alignment::Transform& T_a_s_truth,
                                const Eigen::Vector3d& point_s) {
  PlacementError error;
  error.rotation_deg = alignment::RotationErrorDeg(T_a_s_estimate, T_a_s_truth);
  error.translation_m = TranslationErrorAt(T_a_s_estimate, T_a_s_truth, point_s);
  return error;
}

double MapAgreement::Recall() const {
  return original_occupied == 0
             ? 0.0
             : static_cast<double>(recalled) / static_cast<double>(original_occupied);
}

double MapAgreement::OnFreeShare() const {
  return merged_occupied == 0 ? 0.0
                              : static_cast<double>(on_free) / static_cast<double>(merged_occupied);
}

MapAgreement CompareMaps(const octomap::OcTree& original, const octomap::OcTree& merged,
                         const alignment::Transform& T_merged_original,
                         const std::function<bool(const Eigen::Vector3d& p_original)>& counted) {
  MapAgreement agreement;
  for (const Eigen::Vector3d& p_original : OccupiedVoxelCentres(original)) {
    if (!counted(p_original)) continue;
    ++agreement.original_occupied;
    agreement.recalled += OccupiedNear(merged, T_merged_original * p_original);
  }
  const alignment::Transform T_original_merged = T_merged_original.inverse();
  for (const Eigen::Vector3d& p_merged : OccupiedVoxelCentres(merged)) {
    const Eigen::Vector3d p_original = T_original_merged * p_merged;
    if (!counted(p_original)) continue;
    ++agreement.merged_occupied;
    const octomap::OcTreeNode* node =
        original.search(p_original.x(), p_original.y(), p_original.z());
    const bool original_free = node != nullptr && !original.isNodeOccupied(node);
    agreement.on_free += original_free && !OccupiedNear(original, p_original);
  }
  return agreement;
}

}  // namespace atlas::bench
