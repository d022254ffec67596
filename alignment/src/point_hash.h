// Nearest-neighbour queries within a fixed radius on a fixed point set, for ICP's inner loop.
// Cells are twice the radius and each point is listed in every cell its radius ball reaches, so a
// query reads the one cell it falls in: one probe of a KeyIndex, then a short scan.
//
// Thread safety: immutable after construction; Nearest() may be called concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "key_index.h"

namespace atlas::alignment {

class PointHash {
 public:
  // `points` must outlive the hash. `cell` is twice the query radius, metres.
  PointHash(const std::vector<Eigen::Vector3f>& points, double cell);
  // Index of the nearest point within radius() of q, or -1; its squared distance (m^2).
  int Nearest(const Eigen::Vector3f& q, float* distance2) const;
  double radius() const { return cell_ / 2; }
  // Calls f(index) for every point that may lie within radius() of q: a superset, the caller
  // checks the distance.
  template <typename F>
  void ForEachCandidate(const Eigen::Vector3f& q, F&& f) const {
    const int64_t cell = cells_.Find(KeyOf(q));
    if (cell < 0) return;
    for (uint32_t k = begin_[cell]; k < begin_[cell + 1]; ++k) f(members_[k]);
  }

 private:
  uint64_t KeyOf(const Eigen::Vector3f& q) const;
  // Groups the (cell index, point index) listings by cell, in point order within a cell.
  void Build(const std::vector<std::pair<uint32_t, uint32_t>>& listed);

  const std::vector<Eigen::Vector3f>* points_;  // not owned
  double cell_;
  float inv_cell_;
  KeyIndex cells_;                 // cell key -> cell index
  std::vector<uint32_t> begin_;    // cell i's members are members_[begin_[i], begin_[i + 1])
  std::vector<uint32_t> members_;  // point indices, grouped by cell
};

}  // namespace atlas::alignment
