#include "yaw_map.h"

#include <algorithm>
#include <cmath>

#include "map_cloud.h"
#include "terrain_search.h"
#include "yaw_search.h"

namespace atlas::alignment {
namespace {

uint64_t VectorBytes(const std::vector<Eigen::Vector3f>& v) {
  return static_cast<uint64_t>(v.capacity() * sizeof(Eigen::Vector3f));
}

std::vector<Eigen::Vector3f> Rotate(const Eigen::Matrix3f& R,
                                    const std::vector<Eigen::Vector3f>& in) {
  std::vector<Eigen::Vector3f> out(in.size());
  for (size_t i = 0; i < in.size(); ++i) out[i] = R * in[i];
  return out;
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p.cast<double>();
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

}  // namespace

uint64_t YawMap::SizeBytes() const {
  uint64_t bytes = sizeof(YawMap);
  for (const auto* v : {&points, &normals, &verify.sample, &points_level, &normals_level,
                        &free_columns_level, &ground_level, &verify_level}) {
    bytes += VectorBytes(*v);
  }
  if (verify.grid) bytes += sizeof(OccupancyGrid) + verify.grid->size();
  return bytes;
}

void GridHandoff::BuildIfUnclaimed(bool stopped) {
  if (claimed_.exchange(true)) return;
  promise_.set_value(stopped ? nullptr : MakeVerifyGrid(tree_, params_));
}

std::unique_ptr<OccupancyGrid> GridHandoff::Take() {
  if (!claimed_.exchange(true)) return MakeVerifyGrid(tree_, params_);
  return future_.get();
}

absl::StatusOr<std::unique_ptr<YawMap>> PrepareYawMap(const octomap::OcTree& tree,
                                                      const YawSearchParams& params, int threads,
                                                      const PipelineContext& context,
                                                      GridHandoff* grid) {
  auto map = std::make_unique<YawMap>();
  map->resolution = tree.getResolution();
  // A whole multiple of the map resolution: 8 cm voxels binned into 10 cm cells alias into an
  // uneven pattern that spoils the normals.
  map->working_resolution =
      map->resolution *
      std::max(1.0, std::round(params.cloud.working_resolution / map->resolution));
  std::vector<Eigen::Vector3f> full = OccupiedVoxelCentres(tree);
  map->points = VoxelDownsample(full, map->working_resolution);
  map->verify = MakeVerifySample(full, params.verify);
  if (grid == nullptr) map->verify.grid = MakeVerifyGrid(tree, params.verify);
  full.clear();
  full.shrink_to_fit();
  if (absl::Status stop = context.StopStatus("prepare"); !stop.ok()) return stop;
  map->normals =
      EstimateNormals(map->points, params.cloud.normal_radius_cells * map->working_resolution,
                      params.cloud.min_normal_neighbours, threads);
  if (absl::Status stop = context.StopStatus("prepare"); !stop.ok()) return stop;
  map->free_sample_cell = std::max(params.search.cell, map->working_resolution);
  map->leveling = GravityLeveler(params.level).Estimate(map->normals);
  const Eigen::Matrix3f R = map->leveling.R_level_map.cast<float>();
  map->points_level = Rotate(R, map->points);
  map->normals_level = Rotate(R, map->normals);
  map->ground_level = GroundColumns(map->points_level, map->normals_level, params.terrain);
  FreeColumnBuilder free_columns(map->free_sample_cell);
  ForEachFreeRun(tree, map->free_sample_cell,
                 [&](const FreeRun& run) { free_columns.Add(R, run); });
  map->free_columns_level = free_columns.Columns();
  // The refinement takes a random subset of verify_level: ordered for lookups only after it.
  map->verify_level = Rotate(R, map->verify.sample);
  OrderForLookups(&map->verify);
  map->centroid = Centroid(map->points);
  if (grid != nullptr) {
    map->verify.grid = grid->Take();
    if (map->verify.grid == nullptr) {
      if (absl::Status stop = context.StopStatus("prepare"); !stop.ok()) return stop;
      map->verify.grid = MakeVerifyGrid(tree, params.verify);
    }
  }
  return map;
}

}  // namespace atlas::alignment
