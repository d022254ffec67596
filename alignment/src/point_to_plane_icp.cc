#include "point_to_plane_icp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_map>

#include "map_cloud.h"

namespace atlas::alignment {
namespace {

int64_t CellOf(float v, double cell) { return static_cast<int64_t>(std::floor(v / cell)); }

}  // namespace

std::vector<Eigen::Vector3f> Subsample(const std::vector<Eigen::Vector3f>& points,
                                       size_t max_points) {
  if (points.size() <= max_points) return points;
  std::vector<uint32_t> index(points.size());
  std::iota(index.begin(), index.end(), 0u);
  std::mt19937 rng(12345u);  // fixed seed: results are reproducible
  std::shuffle(index.begin(), index.end(), rng);
  std::vector<Eigen::Vector3f> out;
  out.reserve(max_points);
  for (size_t i = 0; i < max_points; ++i) out.push_back(points[index[i]]);
  return out;
}

PointToPlaneIcp::PointToPlaneIcp(IcpParams params,
                                 const std::vector<Eigen::Vector3f>& target_points,
                                 const std::vector<Eigen::Vector3f>& target_normals,
                                 double working_resolution)
    : params_(params) {
  const double fine = params_.fine_distance > 0 ? params_.fine_distance : 1.5 * working_resolution;
  std::vector<double> radii;
  double r = std::max(params_.coarse_distance, fine);
  for (int level = 0; level < std::max(1, params_.levels) - 1 && r > fine * 1.01; ++level) {
    radii.push_back(r);
    r = std::max(fine, r / 2);
  }
  radii.push_back(fine);
  for (double radius : radii) {
    auto level = std::make_unique<Level>();
    const double thin = radius / 3.0;
    std::unordered_map<uint64_t, bool> taken;
    for (size_t i = 0; i < target_points.size(); ++i) {
      if (target_normals[i].squaredNorm() < 0.5f) continue;
      const auto& p = target_points[i];
      if (thin > working_resolution * 1.01 &&
          !taken
               .emplace(PackCell(CellOf(p.x(), thin), CellOf(p.y(), thin), CellOf(p.z(), thin)),
                        true)
               .second) {
        continue;
      }
      level->points.push_back(p);
      level->normals.push_back(target_normals[i]);
    }
    level->hash = std::make_unique<PointHash>(level->points, 2.0 * radius);
    levels_.push_back(std::move(level));
  }
}

IcpResult PointToPlaneIcp::RunLevel(const std::vector<Eigen::Vector3f>& source, const Level& level,
                                    const Eigen::Isometry3d& initial,
                                    const StopPredicate& should_stop) const {
  const PointHash& hash = *level.hash;
  const auto& normals = level.normals;
  const auto& points = level.points;
  IcpResult result;
  result.T_target_source = initial;
  const double radius = hash.radius();
  const double conv_rot = params_.convergence_rotation_deg * M_PI / 180.0;
  for (int iteration = 0; iteration < params_.max_iterations; ++iteration) {
    if (should_stop && should_stop()) {
      result.stopped = true;
      return result;  // ok stays false
    }
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    const Eigen::Matrix3f R = result.T_target_source.rotation().cast<float>();
    const Eigen::Vector3f t = result.T_target_source.translation().cast<float>();
    // The rotation is linearised about the moved source's centroid, not the frame origin: maps
    // lie up to hundreds of metres from their origin, where a rotation about the origin is mostly
    // a translation, the damping then favours tilting over shifting, and the pose ends up
    // tilted by a fraction of a degree (metres at the origin).
    Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
    for (const auto& ps : source) pivot += (R * ps + t).cast<double>();
    if (!source.empty()) pivot /= static_cast<double>(source.size());
    Eigen::Matrix3d Htt = Eigen::Matrix3d::Zero();
    double sum_w = 0.0;
    int count = 0;
    double sum_r2 = 0.0;
    for (const auto& ps : source) {
      const Eigen::Vector3f p = R * ps + t;
      float d2 = 0;
      const int k = hash.Nearest(p, &d2);
      if (k < 0) continue;
      const Eigen::Vector3d n = normals[k].cast<double>();
      const Eigen::Vector3d pd = p.cast<double>();
      const double r = n.dot(pd - points[k].cast<double>());
      const double u = d2 / (radius * radius);
      const double w = (1.0 - u) * (1.0 - u);  // Tukey biweight on the point distance
      Eigen::Matrix<double, 6, 1> J;
      J.head<3>() = (pd - pivot).cross(n);
      J.tail<3>() = n;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
      Htt.noalias() += w * n * n.transpose();
      sum_w += w;
      sum_r2 += r * r;
      ++count;
    }
    result.correspondences = count;
    result.rms = count > 0 ? std::sqrt(sum_r2 / count) : 0.0;
    result.translation_information = sum_w > 0 ? Eigen::Matrix3d(Htt / sum_w) : Htt;
    if (count < params_.min_correspondences) return result;  // ok stays false
    ++result.iterations;
    const double lambda = params_.damping * H.trace() / 6.0 + 1e-9;
    H.diagonal().array() += lambda;
    const Eigen::Matrix<double, 6, 1> delta = -H.ldlt().solve(g);
    if (!delta.allFinite()) return result;
    const Eigen::Vector3d omega = delta.head<3>();
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    if (omega.norm() > 0)
      step.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
    // x -> R (x - pivot) + pivot + t
    step.translation() = pivot - step.linear() * pivot + delta.tail<3>();
    result.T_target_source = step * result.T_target_source;
    if (delta.tail<3>().norm() < params_.convergence_translation && omega.norm() < conv_rot) break;
  }
  result.ok = true;
  return result;
}

IcpResult PointToPlaneIcp::Align(const std::vector<Eigen::Vector3f>& source,
                                 const Eigen::Isometry3d& T_target_source_initial,
                                 const StopPredicate& should_stop) const {
  const IcpSource sampled = SampleSource(source);
  const IcpResult coarse = AlignCoarse(sampled, T_target_source_initial, should_stop);
  if (!coarse.ok) return coarse;
  return AlignFinest(sampled, coarse, should_stop);
}

IcpSource PointToPlaneIcp::SampleSource(const std::vector<Eigen::Vector3f>& source) const {
  // A fixed shuffle's prefixes: coarse levels need fewer points, half per level above the
  // finest.
  const std::vector<Eigen::Vector3f> shuffled =
      Subsample(source, static_cast<size_t>(params_.max_points));
  IcpSource sampled;
  for (size_t l = 0; l < levels_.size(); ++l) {
    const size_t finer = levels_.size() - 1 - l;
    const size_t keep = finer == 0
                            ? shuffled.size()
                            : std::max<size_t>(static_cast<size_t>(params_.min_correspondences) * 4,
                                               shuffled.size() >> std::min<size_t>(finer, 8));
    sampled.levels.emplace_back(shuffled.begin(),
                                shuffled.begin() + std::min(keep, shuffled.size()));
    SortAlongMortonCurve(&sampled.levels.back());
  }
  return sampled;
}

IcpResult PointToPlaneIcp::AlignCoarse(const IcpSource& sampled,
                                       const Eigen::Isometry3d& T_target_source_initial,
                                       const StopPredicate& should_stop) const {
  IcpResult result;
  result.T_target_source = T_target_source_initial;
  result.ok = true;
  int iterations = 0;
  for (size_t l = 0; l + 1 < levels_.size(); ++l) {
    result = RunLevel(sampled.levels[l], *levels_[l], result.T_target_source, should_stop);
    iterations += result.iterations;
    if (!result.ok) break;
  }
  result.iterations = iterations;
  return result;
}

IcpResult PointToPlaneIcp::AlignFinest(const IcpSource& sampled, const IcpResult& coarse,
                                       const StopPredicate& should_stop) const {
  IcpResult result =
      RunLevel(sampled.levels.back(), *levels_.back(), coarse.T_target_source, should_stop);
  result.iterations += coarse.iterations;
  return result;
}

IcpResult PointToPlaneIcp::RefineFine(const std::vector<Eigen::Vector3f>& source,
                                      const Eigen::Isometry3d& T_target_source_initial,
                                      const StopPredicate& should_stop) const {
  std::vector<Eigen::Vector3f> sub = Subsample(source, 4 * static_cast<size_t>(params_.max_points));
  SortAlongMortonCurve(&sub);
  return RunLevel(sub, *levels_.back(), T_target_source_initial, should_stop);
}

Eigen::Matrix<double, 6, 6> PointToPlaneIcp::Information(const std::vector<Eigen::Vector3f>& source,
                                                         const Eigen::Isometry3d& T_target_source,
                                                         const Eigen::Vector3d& pivot_target,
                                                         double min_sigma) const {
  const std::vector<Eigen::Vector3f> sub =
      Subsample(source, 4 * static_cast<size_t>(params_.max_points));
  const Level& level = *levels_.back();
  const double radius = level.hash->radius();
  const Eigen::Matrix3f R = T_target_source.rotation().cast<float>();
  const Eigen::Vector3f t = T_target_source.translation().cast<float>();
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_w = 0.0, sum_wr2 = 0.0;
  for (const auto& ps : sub) {
    const Eigen::Vector3f p = R * ps + t;
    float d2 = 0;
    const int k = level.hash->Nearest(p, &d2);
    if (k < 0) continue;
    const Eigen::Vector3d n = level.normals[k].cast<double>();
    const Eigen::Vector3d pd = p.cast<double>();
    const double r = n.dot(pd - level.points[k].cast<double>());
    const double u = d2 / (radius * radius);
    const double w = (1.0 - u) * (1.0 - u);  // the same Tukey weight as the iterations
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = (pd - pivot_target).cross(n);
    J.tail<3>() = n;
    H.noalias() += w * J * J.transpose();
    sum_w += w;
    sum_wr2 += w * r * r;
  }
  if (sum_w <= 0) return Eigen::Matrix<double, 6, 6>::Zero();
  const double variance = std::max(sum_wr2 / sum_w, min_sigma * min_sigma);
  return H / variance;
}

}  // namespace atlas::alignment
