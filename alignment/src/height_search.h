// 1D search of the height offset for a yaw + x-y hypothesis: every model point votes for
// z_scene - z_model with every scene point of the same 2D column; the smoothed histogram's
// peaks are the offset hypotheses.
//
// Only horizontal surfaces (ground, floors, ceilings, table tops) pin the height: a wall gives a
// broad triangle whose apex moves with the crop of the two maps, and a tree column gives a
// tall one. Pairs of horizontal-surface points therefore vote with full weight, the rest with
// `HeightParams::other_weight`. Several well-separated peaks are returned so that verification,
// not the histogram, picks between, e.g., the ground and a terrace 2 m above it.
//
// Thread safety: HeightSearcher is immutable after construction; Search() may be called
// concurrently.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "atlas/alignment/yaw_search_params.h"

namespace atlas::alignment {

struct HeightPeak {
  double dz = 0.0;       // metres: p_scene = Rz(yaw) p_model + (t_xy, dz)
  double support = 0.0;  // weighted votes at the peak (relative only)
};

class HeightSearcher {
 public:
  // Scene points and normals (leveled frame; a zero normal is "unknown") binned in columns of
  // `cell` metres; histogram bins are `cell` too.
  HeightSearcher(const std::vector<Eigen::Vector3f>& scene_points,
                 const std::vector<Eigen::Vector3f>& scene_normals, double cell,
                 HeightParams params);

  // Best peak first, at most params.peaks; empty when no model point meets a scene column.
  std::vector<HeightPeak> Search(const std::vector<Eigen::Vector3f>& model_points,
                                 const std::vector<Eigen::Vector3f>& model_normals, double yaw,
                                 const Eigen::Vector2d& t_xy) const;

 private:
  struct Sample {
    float z;
    float weight;
  };
  float Weight(const Eigen::Vector3f& normal) const;

  double cell_;
  HeightParams params_;
  float z_min_ = 0, z_max_ = 0;
  std::unordered_map<uint64_t, std::vector<Sample>> columns_;
};

}  // namespace atlas::alignment
