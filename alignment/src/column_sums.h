// Weighted x-y points gathered on a fine 2D grid: one column per cell at the cell's weighted
// centre of mass. The yaw search rotates columns instead of points, and far fewer of them.
//
// Thread safety: ColumnSums is not thread safe; Columns() may be called concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "key_index.h"

namespace atlas::alignment {

// A weighted 2D point: a column of wall surface or free space.
struct Column {
  Eigen::Vector2f xy;
  float weight;  // metres of wall height (wall columns) or of free height (free columns)
};

class ColumnSums {
 public:
  // `cell`: grid edge, metres.
  explicit ColumnSums(double cell) : inv_cell_(1.0 / cell) {}
  void Add(const Eigen::Vector2f& xy, float weight);
  bool SameCell(const Eigen::Vector2f& a, const Eigen::Vector2f& b) const {
    return KeyOf(a) == KeyOf(b);
  }
  // Columns of positive weight, sorted by x then y: the same whatever order points came in.
  std::vector<Column> Columns() const;

 private:
  uint64_t KeyOf(const Eigen::Vector2f& xy) const;

  double inv_cell_;
  KeyIndex cells_;
  std::vector<Eigen::Vector3d> sums_;  // per cell: sum w*x, sum w*y, sum w
  uint64_t last_key_ = 0;
  uint32_t last_ = 0;
};

// All of `raw` through one ColumnSums of edge `cell`.
std::vector<Column> Aggregate(const std::vector<Column>& raw, double cell);

}  // namespace atlas::alignment
