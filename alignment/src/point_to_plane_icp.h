// Point-to-plane ICP (Chen & Medioni) with a Tukey weight on the point distance, coarse to fine
// over correspondence radii, Gauss-Newton with Levenberg damping. Nearest neighbours come from a
// hash grid (point_hash.h). The damping keeps directions the target does not constrain (height,
// when a crop holds walls only) where the initial guess put them.
//
// Thread safety: PointToPlaneIcp is immutable after construction; Align() may be called
// concurrently.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "atlas/alignment/yaw_search_params.h"
#include "point_hash.h"

namespace atlas::alignment {

struct IcpResult {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  int correspondences = 0;  // at the last iteration
  double rms = 0.0;         // point-to-plane residual at the last iteration, metres
  int iterations = 0;       // over all levels
  bool ok = false;          // false: too few correspondences at some level, or stopped
  bool stopped = false;     // `should_stop` returned true between iterations
  // Translational block of the (undamped) Gauss-Newton normal matrix at the last iteration,
  // sum w n n^T / sum w over the correspondences (unitless, trace 1). Its eigenvalues say how
  // well the target's surfaces pin the translation: a direction with a near-zero eigenvalue
  // (along a single wall, along a corridor) can slide without changing the residual.
  Eigen::Matrix3d translation_information = Eigen::Matrix3d::Zero();
};

// Polled between iterations; true stops the ICP (the result is then not ok). May be empty.
using StopPredicate = std::function<bool()>;

// Deterministic subsample of at most `max_points` indices' points (stride through a fixed
// shuffle).
std::vector<Eigen::Vector3f> Subsample(const std::vector<Eigen::Vector3f>& points,
                                       size_t max_points);

// The source points of each ICP level (coarse to fine), each set in Morton-curve order so that
// consecutive nearest-neighbour queries probe nearby cells.
struct IcpSource {
  std::vector<std::vector<Eigen::Vector3f>> levels;
};

class PointToPlaneIcp {
 public:
  // target points with unit normals (points whose normal is zero are not used).
  PointToPlaneIcp(IcpParams params, const std::vector<Eigen::Vector3f>& target_points,
                  const std::vector<Eigen::Vector3f>& target_normals, double working_resolution);
  PointToPlaneIcp(const PointToPlaneIcp&) = delete;  // levels_ point into points_
  PointToPlaneIcp& operator=(const PointToPlaneIcp&) = delete;

  // All levels, `source` subsampled to max_points.
  IcpResult Align(const std::vector<Eigen::Vector3f>& source,
                  const Eigen::Isometry3d& T_target_source_initial,
                  const StopPredicate& should_stop = {}) const;
  // Align() in two steps, on `sampled` = SampleSource(source), which a caller aligning the same
  // source from many initial poses keeps: every level but the finest, then the finest from
  // where that ended.
  IcpSource SampleSource(const std::vector<Eigen::Vector3f>& source) const;
  IcpResult AlignCoarse(const IcpSource& sampled, const Eigen::Isometry3d& T_target_source_initial,
                        const StopPredicate& should_stop = {}) const;
  IcpResult AlignFinest(const IcpSource& sampled, const IcpResult& coarse,
                        const StopPredicate& should_stop = {}) const;
  size_t levels() const { return levels_.size(); }
  // The finest level only, with every point of `source` (up to 4 x max_points).
  IcpResult RefineFine(const std::vector<Eigen::Vector3f>& source,
                       const Eigen::Isometry3d& T_target_source_initial,
                       const StopPredicate& should_stop = {}) const;

  // Information of the pose T_target_source (inverse covariance of a small perturbation
  // (rx, ry, rz, tx, ty, tz) applied in the target frame, rotation about `pivot_target`):
  // sum w J J^T over the finest level's correspondences of `source` (up to 4 x max_points),
  // divided by the weighted residual variance, which is floored at min_sigma^2 (metres) so that
  // an exact synthetic fit does not claim infinite certainty. Zero without correspondences.
  Eigen::Matrix<double, 6, 6> Information(const std::vector<Eigen::Vector3f>& source,
                                          const Eigen::Isometry3d& T_target_source,
                                          const Eigen::Vector3d& pivot_target,
                                          double min_sigma) const;

 private:
  // The target of one level, thinned to a third of its radius so that a radius query meets
  // a bounded number of candidates.
  struct Level {
    std::vector<Eigen::Vector3f> points, normals;
    std::unique_ptr<PointHash> hash;  // radius = the level's; points into `points`
  };
  IcpResult RunLevel(const std::vector<Eigen::Vector3f>& source, const Level& level,
                     const Eigen::Isometry3d& initial, const StopPredicate& should_stop) const;

  IcpParams params_;
  std::vector<std::unique_ptr<Level>> levels_;  // coarse to fine
};

}  // namespace atlas::alignment
