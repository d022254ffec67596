// Scoring of one alignment against its ground truth, and the suite summary statistics.
// The success rule is the harness's contract and lives here only: every runner's answers (ours
// and the Python peer's) are scored by these functions (bench_scoring.h, atlas_bench_score).
//
// Thread safety: free functions on values, safe to call concurrently.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atlas/alignment/frames.h"

namespace atlas::bench {

// Translation errors are measured at two places. At the model frame's origin the error of a map
// whose data lies far from its origin is mostly lever arm (0.1 deg at 200 m is 0.35 m), so the
// rule judges the error at the model's occupied centroid, where the merged voxels are.
struct PoseErrors {
  double rotation_deg = 0.0;            // angle of R_est^T R_true, degrees
  double translation_m = 0.0;           // || t_est - t_true ||: error at the model origin, metres
  double centroid_translation_m = 0.0;  // || T_est c - T_true c ||, c the model centroid, metres
  double t_err = 0.0;                   // thesis T_err = || T_est inv(T_true) - I ||_F, mixed
};

// || T_est p - T_true p ||: how far the estimate puts the model point p from where it belongs.
double TranslationErrorAt(const alignment::Transform& estimate, const alignment::Transform& truth,
                          const Eigen::Vector3d& point_model);

// centroid_model: mean centre of the model map's occupied voxels, model frame, metres.
PoseErrors ComputePoseErrors(const alignment::Transform& estimate,
                             const alignment::Transform& truth,
                             const Eigen::Vector3d& centroid_model);

// Largest centroid translation error still counted as right: max(0.1 m, 2 x resolution), metres.
double TranslationTolerance(double resolution_m);
inline constexpr double kRotationToleranceDeg = 1.0;  // largest rotation error counted as right

// True when the pose is within both tolerances (rotation <= 1 deg, centroid translation <=
// tolerance).
bool PoseWithinTolerance(const PoseErrors& errors, double resolution_m);

// How one scenario's answer is judged, given what the method reported.
struct Verdict {
  bool pose_ok = false;               // pose within tolerance (whatever the method reported)
  bool success = false;               // overlapping pair, reported a match, pose within tolerance
  bool correct_reject = false;        // non-overlapping pair, reported no match
  bool false_accept_nomatch = false;  // non-overlapping pair, reported a match
  bool false_accept_wrong_pose = false;  // overlapping pair, reported a match, pose wrong
};
Verdict Judge(bool overlapping, bool reported_match, const PoseErrors& errors, double resolution_m);

// Linear-interpolation percentile (numpy's default), q in [0, 100]; 0 for an empty input.
double Percentile(std::vector<double> values, double q);

}  // namespace atlas::bench
