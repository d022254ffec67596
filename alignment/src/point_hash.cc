#include "point_hash.h"

#include <algorithm>
#include <cmath>

#include "map_cloud.h"

namespace atlas::alignment {
namespace {

// Spreads the packed cell bits over the whole word (splitmix64 finaliser).
uint64_t Mix(uint64_t k) {
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

}  // namespace

PointHash::PointHash(const std::vector<Eigen::Vector3f>& points, double cell)
    : points_(&points), cell_(cell), inv_cell_(static_cast<float>(1.0 / cell)) {
  const float r = static_cast<float>(cell / 2);
  std::vector<std::pair<uint64_t, uint32_t>> keyed;
  keyed.reserve(points.size() * 4);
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
          keyed.emplace_back(PackCell(x, y, z), static_cast<uint32_t>(i));
        }
      }
    }
  }
  Build(std::move(keyed));
}

void PointHash::Build(std::vector<std::pair<uint64_t, uint32_t>> keyed) {
  std::sort(keyed.begin(), keyed.end());
  size_t cells = 0;
  for (size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) ++cells;
  }
  size_t capacity = 16;
  while (capacity < 2 * cells) capacity *= 2;
  slots_.assign(capacity, Slot{});
  mask_ = capacity - 1;
  members_.resize(keyed.size());
  for (size_t i = 0; i < keyed.size();) {
    size_t j = i;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) {
      members_[j] = keyed[j].second;
    }
    uint64_t s = Mix(keyed[i].first) & mask_;
    while (slots_[s].key != kEmpty) s = (s + 1) & mask_;
    slots_[s] = Slot{keyed[i].first, static_cast<uint32_t>(i), static_cast<uint32_t>(j)};
    i = j;
  }
}

uint64_t PointHash::KeyOf(const Eigen::Vector3f& q) const {
  return PackCell(static_cast<int64_t>(std::floor(q.x() * inv_cell_)),
                  static_cast<int64_t>(std::floor(q.y() * inv_cell_)),
                  static_cast<int64_t>(std::floor(q.z() * inv_cell_)));
}

const PointHash::Slot* PointHash::Find(uint64_t key) const {
  for (uint64_t s = Mix(key) & mask_;; s = (s + 1) & mask_) {
    const Slot& slot = slots_[s];
    if (slot.key == key) return &slot;
    if (slot.key == kEmpty) return nullptr;
  }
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
