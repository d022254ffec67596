#include "submap_cuts.h"

#include <algorithm>

#include "atlas/alignment/octree_codec.h"
#include "bench_octree_io.h"
#include "scenario.h"

namespace atlas::bench {
namespace {

// Start of tile i of n over [lo, hi] and its length, neighbours sharing `overlap` of a tile:
// n tiles of length L at stride s = (1 - overlap) L cover (n - 1) s + L = hi - lo.
std::pair<double, double> TileSpan(double lo, double hi, int n, int i, double overlap) {
  const double length = (hi - lo) / ((n - 1) * (1.0 - overlap) + 1.0);
  return {lo + i * (1.0 - overlap) * length, length};
}

}  // namespace

std::vector<alignment::Box> TileBoxes(const TileLayout& layout) {
  std::vector<alignment::Box> boxes;
  const alignment::Box& a = layout.area;
  for (int row = 0; row < layout.rows; ++row) {
    const auto [y0, dy] = TileSpan(a.min.y(), a.max.y(), layout.rows, row, layout.overlap);
    for (int column = 0; column < layout.columns; ++column) {
      const auto [x0, dx] = TileSpan(a.min.x(), a.max.x(), layout.columns, column, layout.overlap);
      boxes.push_back(alignment::Box::FromCorners(Eigen::Vector3d(x0, y0, a.min.z()),
                                                  Eigen::Vector3d(x0 + dx, y0 + dy, a.max.z())));
    }
  }
  return boxes;
}

alignment::Transform RandomRigidPose(const RandomPoseParams& params, Rng& rng) {
  const double roll = rng.Uniform(-params.max_tilt_deg, params.max_tilt_deg);
  const double pitch = rng.Uniform(-params.max_tilt_deg, params.max_tilt_deg);
  const double yaw = rng.Uniform(-180.0, 180.0);
  const Eigen::Vector3d shift(rng.Uniform(-params.max_shift, params.max_shift),
                              rng.Uniform(-params.max_shift, params.max_shift),
                              rng.Uniform(-params.max_lift, params.max_lift));
  return TransformFromXyzRpy(shift, Eigen::Vector3d(roll, pitch, yaw));
}

std::string SubmapCut::EncodeBinary() const {
  return alignment::EncodeOctree(*tree, alignment::OctreeFormat::kBinary);
}

SubmapCut CutSubmap(const octomap::OcTree& map, const alignment::Box& crop_map,
                    const std::string& id, const alignment::Transform& T_map_submap) {
  CropMoveParams crop;
  crop.box = crop_map;
  crop.T_dst_src = T_map_submap.inverse();
  SubmapCut cut;
  cut.id = id;
  cut.crop_map = crop_map;
  cut.T_map_submap = T_map_submap;
  cut.tree = CropAndMove(map, crop);
  const std::vector<Eigen::Vector3d> occupied = OccupiedVoxelCentres(*cut.tree);
  cut.occupied_voxels = occupied.size();
  cut.centroid_submap = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : occupied) cut.centroid_submap += p;
  if (!occupied.empty()) cut.centroid_submap /= static_cast<double>(occupied.size());
  return cut;
}

std::vector<alignment::Transform> RandomRigidPoses(size_t count, const RandomPoseParams& params,
                                                   uint64_t seed) {
  Rng rng(seed);
  std::vector<alignment::Transform> poses;
  for (size_t i = 0; i < count; ++i) poses.push_back(RandomRigidPose(params, rng));
  return poses;
}

std::vector<SubmapCut> CutSubmaps(const octomap::OcTree& map,
                                  const std::vector<alignment::Box>& boxes,
                                  const std::string& id_prefix, const RandomPoseParams& pose,
                                  uint64_t seed) {
  const std::vector<alignment::Transform> poses = RandomRigidPoses(boxes.size(), pose, seed);
  std::vector<SubmapCut> cuts;
  cuts.reserve(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i) {
    cuts.push_back(CutSubmap(map, boxes[i], id_prefix + std::to_string(i), poses[i]));
  }
  return cuts;
}

}  // namespace atlas::bench
