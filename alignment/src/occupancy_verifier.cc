#include "occupancy_verifier.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "map_cloud.h"
#include "point_to_plane_icp.h"

namespace atlas::alignment {
namespace {

// floor(a / 2^shift) for signed a.
int64_t FloorShift(int64_t a, int shift) {
  return a >= 0 ? (a >> shift) : -((-a - 1) >> shift) - 1;
}

}  // namespace

OccupancyGrid::OccupancyGrid(const octomap::OcTree& tree, double max_cells) {
  const double res = tree.getResolution();
  const int depth = static_cast<int>(tree.getTreeDepth());
  const int64_t key_offset = static_cast<int64_t>(1) << (depth - 1);  // OctoMap's tree_max_val
  // Bounds of known space in voxel indices (index = key - offset = floor(coord / res)).
  int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getIndexKey();
    const int64_t span = static_cast<int64_t>(1) << (depth - static_cast<int>(it.getDepth()));
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<int64_t>(k[a]) - key_offset);
      hi[a] = std::max(hi[a], static_cast<int64_t>(k[a]) - key_offset + span - 1);
    }
  }
  if (lo[0] > hi[0]) {
    cell_ = res;
    inv_cell_ = 1.0 / res;
    return;
  }
  int shift = 0;
  auto cells_at = [&](int s) {
    double c = 1;
    for (int a = 0; a < 3; ++a)
      c *= static_cast<double>(FloorShift(hi[a], s) - FloorShift(lo[a], s) + 1);
    return c;
  };
  while (cells_at(shift) > max_cells && shift < 8) ++shift;
  cell_ = res * static_cast<double>(1 << shift);
  inv_cell_ = 1.0 / cell_;
  for (int a = 0; a < 3; ++a) {
    origin_[a] = FloorShift(lo[a], shift);
    dims_[a] = FloorShift(hi[a], shift) - origin_[a] + 1;
  }
  cells_.assign(static_cast<size_t>(dims_[0] * dims_[1] * dims_[2]), 0);
  auto index = [&](int64_t x, int64_t y, int64_t z) {
    return (static_cast<size_t>(z) * dims_[1] + y) * dims_[0] + x;
  };
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const uint8_t flag = tree.isNodeOccupied(*it) ? kOccupied : kFree;
    const octomap::OcTreeKey k = it.getIndexKey();
    const int64_t span = static_cast<int64_t>(1) << (depth - static_cast<int>(it.getDepth()));
    int64_t b[3], e[3];
    for (int a = 0; a < 3; ++a) {
      const int64_t v = static_cast<int64_t>(k[a]) - key_offset;
      b[a] = FloorShift(v, shift) - origin_[a];
      e[a] = FloorShift(v + span - 1, shift) - origin_[a];
    }
    for (int64_t z = b[2]; z <= e[2]; ++z) {
      for (int64_t y = b[1]; y <= e[1]; ++y) {
        for (int64_t x = b[0]; x <= e[0]; ++x) cells_[index(x, y, z)] |= flag;
      }
    }
  }
  // Dilate occupied into kNearOccupied: "on occupied within one voxel".
  for (int64_t z = 0; z < dims_[2]; ++z) {
    for (int64_t y = 0; y < dims_[1]; ++y) {
      for (int64_t x = 0; x < dims_[0]; ++x) {
        if (!(cells_[index(x, y, z)] & kOccupied)) continue;
        for (int64_t dz = std::max<int64_t>(0, z - 1); dz <= std::min(dims_[2] - 1, z + 1); ++dz) {
          for (int64_t dy = std::max<int64_t>(0, y - 1); dy <= std::min(dims_[1] - 1, y + 1);
               ++dy) {
            for (int64_t dx = std::max<int64_t>(0, x - 1); dx <= std::min(dims_[0] - 1, x + 1);
                 ++dx) {
              cells_[index(dx, dy, dz)] |= kNearOccupied;
            }
          }
        }
      }
    }
  }
}

std::unique_ptr<OccupancyGrid> MakeVerifyGrid(const octomap::OcTree& tree,
                                              const VerifyParams& params) {
  return std::make_unique<OccupancyGrid>(tree, params.max_grid_cells);
}

VerifyData MakeVerifySample(const std::vector<Eigen::Vector3f>& occupied,
                            const VerifyParams& params) {
  VerifyData data;
  data.sample = Subsample(occupied, static_cast<size_t>(std::max(1, params.max_points)));
  data.occupied_total = occupied.size();
  return data;
}

void OrderForLookups(VerifyData* data) { SortAlongMortonCurve(&data->sample); }

VerifyData MakeVerifyData(const octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& occupied,
                          const VerifyParams& params) {
  VerifyData data = MakeVerifySample(occupied, params);
  data.grid = MakeVerifyGrid(tree, params);
  OrderForLookups(&data);
  return data;
}

void Verification::ExportScores(std::map<std::string, double>* scores) const {
  (*scores)["agree_model_in_scene"] = agree_ms;
  (*scores)["conflict_model_in_scene"] = conflict_ms;
  (*scores)["agree_scene_in_model"] = agree_sm;
  (*scores)["conflict_scene_in_model"] = conflict_sm;
  (*scores)["overlap_model"] = overlap_model;
  (*scores)["overlap_scene"] = overlap_scene;
  (*scores)["conflict_ratio_model"] = conflict_ratio_model;
  (*scores)["conflict_ratio_scene"] = conflict_ratio_scene;
  (*scores)["score"] = score;
}

Verification OccupancyVerifier::Verify(const VerifyMap& scene, const VerifyMap& model,
                                       const Eigen::Isometry3d& T_scene_model) const {
  Verification v;
  auto count = [](const OccupancyGrid& grid, const std::vector<Eigen::Vector3f>& points,
                  const Eigen::Isometry3d& T, int* agree, int* conflict) {
    const Eigen::Matrix3f R = T.rotation().cast<float>();
    const Eigen::Vector3f t = T.translation().cast<float>();
    for (const auto& p : points) {
      const uint8_t s = grid.At(R * p + t);
      if (s & OccupancyGrid::kNearOccupied) {
        ++*agree;
      } else if (s & OccupancyGrid::kFree) {
        ++*conflict;
      }
    }
  };
  count(*scene.grid, *model.occupied_sample, T_scene_model, &v.agree_ms, &v.conflict_ms);
  count(*model.grid, *scene.occupied_sample, T_scene_model.inverse(), &v.agree_sm, &v.conflict_sm);
  v.sampled_m = static_cast<int>(model.occupied_sample->size());
  v.sampled_s = static_cast<int>(scene.occupied_sample->size());
  const double nm = std::max(1, v.sampled_m), ns = std::max(1, v.sampled_s);
  v.overlap_model = v.agree_ms / nm;
  v.overlap_scene = v.agree_sm / ns;
  v.conflict_ratio_model = v.conflict_ms / std::max(1.0, double(v.agree_ms + v.conflict_ms));
  v.conflict_ratio_scene = v.conflict_sm / std::max(1.0, double(v.agree_sm + v.conflict_sm));
  v.score = v.overlap_model + v.overlap_scene -
            params_.conflict_weight * (v.conflict_ms / nm + v.conflict_sm / ns);
  const double agree_total_m = v.overlap_model * static_cast<double>(model.occupied_total);
  const double agree_total_s = v.overlap_scene * static_cast<double>(scene.occupied_total);
  std::ostringstream why;
  why.precision(3);
  if (v.conflict_ratio_model > params_.max_conflict_ratio) {
    why << "model occupied in scene free: conflict ratio " << v.conflict_ratio_model << " > "
        << params_.max_conflict_ratio;
  } else if (v.conflict_ratio_scene > params_.max_conflict_ratio) {
    why << "scene occupied in model free: conflict ratio " << v.conflict_ratio_scene << " > "
        << params_.max_conflict_ratio;
  } else if (std::min(v.overlap_model, v.overlap_scene) < params_.min_overlap_fraction) {
    why << "overlap too small: " << std::min(v.overlap_model, v.overlap_scene) << " < "
        << params_.min_overlap_fraction;
  } else if (std::min(agree_total_m, agree_total_s) < params_.min_agree_voxels) {
    why << "too few agreeing voxels: " << std::min(agree_total_m, agree_total_s) << " < "
        << params_.min_agree_voxels;
  }
  v.failure = why.str();
  v.passes = v.failure.empty();
  return v;
}

}  // namespace atlas::alignment
