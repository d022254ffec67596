#include "bench_metrics.h"

#include <algorithm>
#include <cmath>

namespace atlas::bench {

double TranslationErrorAt(const alignment::Transform& estimate, const alignment::Transform& truth,
                          const Eigen::Vector3d& point_model) {
  return (estimate * point_model - truth * point_model).norm();
}

PoseErrors ComputePoseErrors(const alignment::Transform& estimate,
                             const alignment::Transform& truth,
                             const Eigen::Vector3d& centroid_model) {
  PoseErrors errors;
  errors.rotation_deg = alignment::RotationErrorDeg(estimate, truth);
  errors.translation_m = alignment::TranslationError(estimate, truth);
  errors.centroid_translation_m = TranslationErrorAt(estimate, truth, centroid_model);
  errors.t_err = alignment::ThesisTErr(estimate, truth);
  return errors;
}

double TranslationTolerance(double resolution_m) { return std::max(0.1, 2.0 * resolution_m); }

bool PoseWithinTolerance(const PoseErrors& errors, double resolution_m) {
  // NaN errors (a broken estimate) fail both comparisons, so they never count as right.
  return errors.rotation_deg <= kRotationToleranceDeg &&
         errors.centroid_translation_m <= TranslationTolerance(resolution_m);
}

Verdict Judge(bool overlapping, bool reported_match, const PoseErrors& errors,
              double resolution_m) {
  Verdict verdict;
  verdict.pose_ok = overlapping && PoseWithinTolerance(errors, resolution_m);
  if (overlapping) {
    verdict.success = reported_match && verdict.pose_ok;
    verdict.false_accept_wrong_pose = reported_match && !verdict.pose_ok;
  } else {
    verdict.correct_reject = !reported_match;
    verdict.false_accept_nomatch = reported_match;
  }
  return verdict;
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lower = static_cast<size_t>(std::floor(rank));
  const size_t upper = std::min(lower + 1, values.size() - 1);
  const double fraction = rank - static_cast<double>(lower);
  return values[lower] + fraction * (values[upper] - values[lower]);
}

}  // namespace atlas::bench
