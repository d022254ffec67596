#include "column_sums.h"

#include <algorithm>
#include <cmath>

#include "map_cloud.h"

namespace atlas::alignment {

uint64_t ColumnSums::KeyOf(const Eigen::Vector2f& xy) const {
  return PackCell(static_cast<int64_t>(std::floor(xy.x() * inv_cell_)),
                  static_cast<int64_t>(std::floor(xy.y() * inv_cell_)), 0);
}

void ColumnSums::Add(const Eigen::Vector2f& xy, float weight) {
  const uint64_t key = KeyOf(xy);
  // Points often come cell by cell (a free leaf's samples column by column): reusing the last
  // cell saves table probes, which miss the cache on a large map.
  if (sums_.empty() || key != last_key_) {
    bool inserted = false;
    last_ = cells_.Insert(key, &inserted);
    if (inserted) sums_.push_back(Eigen::Vector3d::Zero());
    last_key_ = key;
  }
  sums_[last_] += Eigen::Vector3d(xy.x() * weight, xy.y() * weight, weight);
}

std::vector<Column> ColumnSums::Columns() const {
  std::vector<Column> out;
  out.reserve(sums_.size());
  for (const Eigen::Vector3d& sum : sums_) {
    if (sum.z() <= 0) continue;
    out.push_back({Eigen::Vector2f(static_cast<float>(sum.x() / sum.z()),
                                   static_cast<float>(sum.y() / sum.z())),
                   static_cast<float>(sum.z())});
  }
  std::sort(out.begin(), out.end(), [](const Column& a, const Column& b) {
    return a.xy.x() != b.xy.x() ? a.xy.x() < b.xy.x() : a.xy.y() < b.xy.y();
  });
  return out;
}

std::vector<Column> Aggregate(const std::vector<Column>& raw, double cell) {
  ColumnSums sums(cell);
  for (const Column& c : raw) sums.Add(c.xy, c.weight);
  return sums.Columns();
}

}  // namespace atlas::alignment
