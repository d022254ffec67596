// The second source of yaw + x-y hypotheses, for maps with little wall in their overlap (open
// campus, parks, slopes): the shape of the ground. Each map's ground is a height image (the
// lowest horizontal surface per column); its gradient does not depend on the unknown height
// offset, and turns with the map, so
//
//   score(yaw, s) = sum_x  grad h_scene(x + s) . grad h_model(x)      (model turned by yaw)
//
// is a two-channel correlation (x and y slopes) on the same engine as the wall search. Slopes
// are capped, so a roof edge counts like a steep bank and not like a cliff.
//
// Thread safety: TerrainSearcher is immutable; Search() may be called concurrently.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "atlas/alignment/yaw_search_params.h"
#include "correlation_engine.h"

namespace atlas::alignment {

// The ground of one map (leveled frame) in columns of `cell` metres: x, y of the column's ground
// points' centre, z = their mean height. Ground points are points with a near-vertical normal
// within `params.layer` above the lowest such point of their column.
std::vector<Eigen::Vector3f> GroundColumns(const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<Eigen::Vector3f>& normals,
                                           const TerrainParams& params);

struct TerrainSearchStats {
  double cell = 0.0;                 // image cell used, metres
  double scene_signal = 0.0;         // slope energy of each ground image (sum of |grad h|^2
  double model_signal = 0.0;         //   times the cell area, m^2)
  int yaw_steps = 0;                 // yaws correlated (0: the search did not run)
  bool stopped_early = false;        // out of time before all yaws were tried
  std::vector<double> probe_scores;  // direct scores of the `probes` poses, in their order
};

// What the terrain search calls one hypothesis (its non-maximum suppression).
PeakParams TerrainPeaks(const TerrainParams& p);

class TerrainSearcher {
 public:
  explicit TerrainSearcher(TerrainParams params) : params_(params) {}

  // Best hypotheses first, at most params.top_k. Empty (yaw_steps 0) when either ground carries
  // less slope energy than params.min_signal: flat floors say nothing about yaw.
  std::vector<YawHypothesis> Search(const std::vector<Eigen::Vector3f>& scene_ground,
                                    const std::vector<Eigen::Vector3f>& model_ground, int threads,
                                    const std::function<bool()>& keep_going,
                                    TerrainSearchStats* stats,
                                    const std::vector<YawHypothesis>* probes = nullptr,
                                    const SearchWindow* window = nullptr) const;

 private:
  TerrainParams params_;
};

}  // namespace atlas::alignment
