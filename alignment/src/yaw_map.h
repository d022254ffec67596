// Everything the default pipeline derives from one map, built once (Aligner::Prepare) and read
// by every alignment of that map, in either role (scene or model). Private to the library.
//
// Thread safety: YawMap is immutable once built; PrepareYawMap may be called concurrently;
// GridHandoff is made for one preparing thread and one other thread.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <future>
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
  std::vector<Eigen::Vector3f> ground_level;           // GroundColumns of the leveled points
  double free_sample_cell = 0.0;                       // metres
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of points, map frame

  // Bytes held by the vectors and the grid.
  uint64_t SizeBytes() const;
};

// The verification grid of one map, which either of two threads may build: the thread that
// prepares the map, when it gets there, or another thread that is free earlier. The first to
// claim it builds it, so neither waits for work the other could have done sooner.
class GridHandoff {
 public:
  GridHandoff(const octomap::OcTree& tree, const VerifyParams& params)
      : tree_(tree), params_(params), future_(promise_.get_future()) {}
  // The other thread: builds the grid unless the preparing thread has claimed it already.
  void BuildIfUnclaimed(bool stopped);
  // The preparing thread: builds it now, or waits for the other thread's (null: it stopped).
  std::unique_ptr<OccupancyGrid> Take();

 private:
  const octomap::OcTree& tree_;
  const VerifyParams params_;
  std::atomic<bool> claimed_{false};
  std::promise<std::unique_ptr<OccupancyGrid>> promise_;
  std::future<std::unique_ptr<OccupancyGrid>> future_;
};

// Stops with CANCELLED / DEADLINE_EXCEEDED when the context says so between steps.
// `threads` is this preparation's share of the context's budget.
absl::StatusOr<std::unique_ptr<YawMap>> PrepareYawMap(const octomap::OcTree& tree,
                                                      const YawSearchParams& params, int threads,
                                                      const PipelineContext& context,
                                                      GridHandoff* grid = nullptr);

}  // namespace atlas::alignment
