// Everything the default pipeline derives from one map, built once (Aligner::Prepare) and read
// by every alignment of that map, in either role (scene or model). Private to the library.
//
// Thread safety: YawMap is immutable once built; PrepareYawMap may be called concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/yaw_search_params.h"
#include "gravity_leveling.h"
#include "occupancy_verifier.h"
#include "pipeline.h"

namespace atlas::alignment {

struct YawMap {
  double resolution = 0.0;               // of the source octree, metres
  double working_resolution = 0.0;       // of the working cloud, metres
  std::vector<Eigen::Vector3f> points;   // working cloud, map frame
  std::vector<Eigen::Vector3f> normals;  // of points
  VerifyData verify;  // grid + sample of the full-resolution occupied voxels, map frame
  LevelingResult leveling;
  // Leveled copies (frame "level": map rotated by leveling.R_level_map).
  std::vector<Eigen::Vector3f> points_level, normals_level, verify_level;
  std::vector<Eigen::Vector3f> free_columns_level;     // FreeColumns of the leveled free samples
  double free_sample_cell = 0.0;                       // metres
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of points, map frame

  // Bytes held by the vectors and the grid.
  uint64_t SizeBytes() const;
};

// Stops with CANCELLED / DEADLINE_EXCEEDED when the context says so between steps.
// `threads` is this preparation's share of the context's budget.
absl::StatusOr<std::unique_ptr<YawMap>> PrepareYawMap(const octomap::OcTree& tree,
                                                      const YawSearchParams& params, int threads,
                                                      const PipelineContext& context);

}  // namespace atlas::alignment
