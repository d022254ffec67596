#include "height_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "map_cloud.h"

namespace atlas::alignment {
namespace {

uint64_t ColumnKey(float x, float y, double cell) {
  return PackCell(static_cast<int64_t>(std::floor(x / cell)),
                  static_cast<int64_t>(std::floor(y / cell)), 0);
}

// Local maxima of `smooth`, best first, at least `separation_bins` apart and at least
// `min_ratio` of the best; at most `count`.
std::vector<int> PickPeaks(const std::vector<double>& smooth, int count, int separation_bins,
                           double min_ratio) {
  std::vector<int> order(smooth.size());
  for (size_t b = 0; b < smooth.size(); ++b) order[b] = static_cast<int>(b);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return smooth[a] > smooth[b]; });
  std::vector<int> picked;
  for (const int b : order) {
    if (static_cast<int>(picked.size()) >= count || smooth[b] <= 0) break;
    if (!picked.empty() && smooth[b] < min_ratio * smooth[picked.front()]) break;
    const bool left_ok = b == 0 || smooth[b - 1] <= smooth[b];
    const bool right_ok = b + 1 == static_cast<int>(smooth.size()) || smooth[b + 1] <= smooth[b];
    if (!left_ok || !right_ok) continue;
    bool near = false;
    for (const int q : picked) near = near || std::abs(q - b) < separation_bins;
    if (!near) picked.push_back(b);
  }
  return picked;
}

}  // namespace

HeightSearcher::HeightSearcher(const std::vector<Eigen::Vector3f>& scene_points,
                               const std::vector<Eigen::Vector3f>& scene_normals, double cell,
                               HeightParams params)
    : cell_(cell), params_(params) {
  z_min_ = 1e30f;
  z_max_ = -1e30f;
  for (size_t i = 0; i < scene_points.size(); ++i) {
    const Eigen::Vector3f& p = scene_points[i];
    const float w = i < scene_normals.size() ? Weight(scene_normals[i]) : Weight({0, 0, 0});
    columns_[ColumnKey(p.x(), p.y(), cell)].push_back({p.z(), w});
    z_min_ = std::min(z_min_, p.z());
    z_max_ = std::max(z_max_, p.z());
  }
}

float HeightSearcher::Weight(const Eigen::Vector3f& normal) const {
  const bool horizontal_surface =
      normal.squaredNorm() > 0.5f && std::abs(normal.z()) >= params_.horizontal_normal_min_z;
  return horizontal_surface ? 1.0f : static_cast<float>(params_.other_weight);
}

std::vector<HeightPeak> HeightSearcher::Search(const std::vector<Eigen::Vector3f>& model_points,
                                               const std::vector<Eigen::Vector3f>& model_normals,
                                               double yaw, const Eigen::Vector2d& t_xy) const {
  if (model_points.empty() || columns_.empty()) return {};
  float m_min = 1e30f, m_max = -1e30f;
  for (const auto& p : model_points) {
    m_min = std::min(m_min, p.z());
    m_max = std::max(m_max, p.z());
  }
  const double lo = z_min_ - m_max - cell_, hi = z_max_ - m_min + cell_;
  const int bins = static_cast<int>(std::ceil((hi - lo) / cell_)) + 1;
  std::vector<double> histogram(bins, 0.0);
  const Eigen::Matrix2f R = Eigen::Rotation2D<float>(static_cast<float>(yaw)).toRotationMatrix();
  const Eigen::Vector2f t = t_xy.cast<float>();
  // A fixed stride keeps the vote count bounded and the result deterministic.
  const size_t stride =
      std::max<size_t>(1, model_points.size() / std::max(1, params_.max_model_points));
  for (size_t i = 0; i < model_points.size(); i += stride) {
    const Eigen::Vector3f& p = model_points[i];
    const Eigen::Vector2f q = R * p.head<2>() + t;
    const auto it = columns_.find(ColumnKey(q.x(), q.y(), cell_));
    if (it == columns_.end()) continue;
    const float w_model = i < model_normals.size() ? Weight(model_normals[i]) : Weight({0, 0, 0});
    for (const Sample& s : it->second) {
      const int b = static_cast<int>(std::floor((s.z - p.z() - lo) / cell_));
      if (b >= 0 && b < bins) histogram[b] += w_model * s.weight;
    }
  }
  // [1 2 1] smoothing, then each peak with a parabolic vertex.
  std::vector<double> smooth(bins, 0.0);
  for (int b = 0; b < bins; ++b) {
    smooth[b] =
        2 * histogram[b] + (b > 0 ? histogram[b - 1] : 0) + (b + 1 < bins ? histogram[b + 1] : 0);
  }
  const int separation = std::max(1, static_cast<int>(std::ceil(params_.min_separation / cell_)));
  std::vector<HeightPeak> out;
  for (const int best :
       PickPeaks(smooth, std::max(1, params_.peaks), separation, params_.min_peak_ratio)) {
    double offset = 0.0;
    if (best > 0 && best + 1 < bins) {
      const double l = smooth[best - 1], c = smooth[best], r = smooth[best + 1];
      const double d = l - 2 * c + r;
      if (d < 0) offset = std::clamp(0.5 * (l - r) / d, -0.5, 0.5);
    }
    out.push_back({lo + (best + 0.5 + offset) * cell_, smooth[best] / 4.0});
  }
  return out;
}

}  // namespace atlas::alignment
