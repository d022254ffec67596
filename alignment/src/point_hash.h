// Nearest-neighbour queries within a fixed radius on a fixed point set, for ICP's inner loop.
// Cells are twice the radius and each point is listed in every cell its radius ball reaches, so a
// query reads the one cell it falls in: one probe of an open-addressing table, then a short scan.
//
// Thread safety: immutable after construction; Nearest() may be called concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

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
    if (const Slot* slot = Find(KeyOf(q))) {
      for (uint32_t k = slot->begin; k < slot->end; ++k) f(members_[k]);
    }
  }

 private:
  struct Slot {
    uint64_t key = kEmpty;
    uint32_t begin = 0, end = 0;  // range of members_
  };
  static constexpr uint64_t kEmpty = ~uint64_t{0};

  uint64_t KeyOf(const Eigen::Vector3f& q) const;
  const Slot* Find(uint64_t key) const;
  void Build(std::vector<std::pair<uint64_t, uint32_t>> keyed);

  const std::vector<Eigen::Vector3f>* points_;  // not owned
  double cell_;
  float inv_cell_;
  std::vector<uint32_t> members_;  // point indices, grouped by cell
  std::vector<Slot> slots_;        // size a power of two, at most half full
  uint64_t mask_ = 0;
};

}  // namespace atlas::alignment
