#include "point_hash.h"

#include <algorithm>
#include <cmath>

#include "map_cloud.h"

namespace atlas::alignment {

PointHash::PointHash(const std::vector<Eigen::Vector3f>& points, double cell)
    : points_(&points), cell_(cell), inv_cell_(static_cast<float>(1.0 / cell)) {
  const float r = static_cast<float>(cell / 2);
  std::vector<std::pair<uint32_t, uint32_t>> listed;
  listed.reserve(points.size() * 4);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = static_cast<int64_t>(std::floor((p[a] - r) * inv_cell_));
      hi[a] = static_cast<int64_t>(std::floor((p[a] + r) * inv_cell_));
    }
    // Every cell the ball's bounding box reaches: at most 2 x 2 x 2 with cell = 2 r.
    for (int64_t x = lo[0]; x <= hi[0]; ++x) {
      for (int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          listed.emplace_back(cells_.Insert(PackCell(x, y, z)), static_cast<uint32_t>(i));
        }
      }
    }
  }
  Build(listed);
}

void PointHash::Build(const std::vector<std::pair<uint32_t, uint32_t>>& listed) {
  // A counting sort: linear, where sorting the listings dominated building the hash.
  begin_.assign(cells_.size() + 1, 0);
  for (const auto& [cell, point] : listed) ++begin_[cell + 1];
  for (size_t c = 1; c < begin_.size(); ++c) begin_[c] += begin_[c - 1];
  std::vector<uint32_t> next(begin_.begin(), begin_.end() - 1);
  members_.resize(listed.size());
  for (const auto& [cell, point] : listed) members_[next[cell]++] = point;
}

uint64_t PointHash::KeyOf(const Eigen::Vector3f& q) const {
  return PackCell(static_cast<int64_t>(std::floor(q.x() * inv_cell_)),
                  static_cast<int64_t>(std::floor(q.y() * inv_cell_)),
                  static_cast<int64_t>(std::floor(q.z() * inv_cell_)));
}

int PointHash::Nearest(const Eigen::Vector3f& q, float* distance2) const {
  const float radius = static_cast<float>(cell_ / 2);
  float best = radius * radius;
  int best_index = -1;
  ForEachCandidate(q, [&](uint32_t k) {
    const float d2 = ((*points_)[k] - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      best_index = static_cast<int>(k);
    }
  });
  if (distance2 != nullptr) *distance2 = best;
  return best_index;
}

}  // namespace atlas::alignment
