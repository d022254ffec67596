// Exhaustive yaw + x-y search for gravity-aligned maps by 2D correlation (FFT over all shifts).
//
// Both leveled maps are projected into 2D images: the wall image holds, per cell, the height of
// wall surface in its column (points whose normal is near horizontal; floors and ceilings carry
// no yaw information and would flood the image); the free image holds the free height of cells
// without walls. For each yaw step the model images are rotated and correlated with the scene's:
//
//   score(yaw, s) = sum  S_wall(x+s) M_wall(x)  -  a * S_free(x+s) M_wall(x)
//                        -  b * S_wall(x+s) M_free(x)
//
// The free terms are what tell the true pose from the 16.5 m corridor repeat of building 079:
// the repeat puts model walls into scene free space (field notes in the design guide).
//
// Thread safety: YawSearcher is immutable; Search() may be called concurrently.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "atlas/alignment/yaw_search_params.h"
#include "column_sums.h"
#include "correlation_engine.h"
#include "map_cloud.h"

namespace atlas::alignment {

// One leveled map as the search sees it.
struct LeveledMap {
  const std::vector<Eigen::Vector3f>* points = nullptr;   // working cloud, leveled frame
  const std::vector<Eigen::Vector3f>* normals = nullptr;  // same size; zero = none
  // Free space as columns (FreeColumns below): x, y in the leveled frame, z = samples in it.
  const std::vector<Eigen::Vector3f>* free_columns = nullptr;
  double free_sample_cell = 0.0;  // spacing of the free samples, metres
  double point_cell = 0.0;        // spacing of points, metres
};

// Free samples (leveled frame, spaced `sample_cell` metres) gathered into columns of half that
// edge: x, y of each column's centre of mass, z = how many samples it holds. Kept per map so
// each search need not go through the millions of samples of a large outdoor map again; taken
// one sample at a time so those samples need not be held at once either.
class FreeColumnBuilder {
 public:
  explicit FreeColumnBuilder(double sample_cell) : sums_(sample_cell / 2) {}
  void Add(const Eigen::Vector3f& sample) { sums_.Add(sample.head<2>(), 1.0f); }
  // A run of a map's samples turned into the leveled frame by R: one entry when the whole run
  // falls into one column, as it does on a level map.
  void Add(const Eigen::Matrix3f& R, const FreeRun& run);
  std::vector<Eigen::Vector3f> Columns() const;

 private:
  ColumnSums sums_;
};

// All of `samples` through one FreeColumnBuilder.
std::vector<Eigen::Vector3f> FreeColumns(const std::vector<Eigen::Vector3f>& samples,
                                         double sample_cell);

struct YawSearchStats {
  int yaw_steps = 0;                 // yaws correlated, both passes (all, or those in the window)
  int coarse_yaw_steps = 0;          // of them in the coarse pass (0: none)
  int grid_x = 0, grid_y = 0;        // FFT size
  double cell = 0.0;                 // 2D cell actually used, metres
  bool stopped_early = false;        // out of time before all yaws were tried
  std::vector<double> probe_scores;  // direct scores of the `probes` poses, in their order
};

class YawSearcher {
 public:
  explicit YawSearcher(CorrelationParams params) : params_(params) {}

  // Best hypotheses first, at most top_k, distinct by nms_radius / nms_yaw_deg.
  // `probes`: optional poses whose correlation score is evaluated directly into
  // stats->probe_scores (to compare a known pose with the peaks).
  // `keep_going` is polled between yaw steps; when it returns false the search stops early.
  // `window` (may be null) restricts the yaws and shifts searched.
  std::vector<YawHypothesis> Search(const LeveledMap& scene, const LeveledMap& model, int threads,
                                    const std::function<bool()>& keep_going, YawSearchStats* stats,
                                    const std::vector<YawHypothesis>* probes = nullptr,
                                    const SearchWindow* window = nullptr) const;

 private:
  CorrelationParams params_;
};

}  // namespace atlas::alignment
