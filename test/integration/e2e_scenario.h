// The end-to-end scenario shared by the end-to-end tests and benchmark: six overlapping tiles of
// fr_078_tidyup (5 cm, neighbours sharing half) from three robots, each tile moved by a seeded
// random rigid pose; then the last robot's new version of its last tile and a further submap,
// both with odometry poses.
//
// Thread safety: immutable after construction.
#pragma once

#include <octomap/OcTree.h>

#include <memory>
#include <string>
#include <vector>

#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "submap_cuts.h"

namespace atlas::integration {

// The part of fr_078_tidyup.bt its rooms fill (map frame, metres).
alignment::Box TidyupArea();

class TidyupScenario {
 public:
  static constexpr int kColumns = 3;
  static constexpr int kRows = 2;

  // Reads fr_078_tidyup.bt from `data_dir`; null when it cannot be read.
  static std::unique_ptr<TidyupScenario> Load(const std::string& data_dir, uint64_t seed);

  const octomap::OcTree& map() const { return *map_; }
  // columns x rows tiles over the area, neighbours sharing half, poses from `seed`.
  std::vector<bench::SubmapCut> Tiles(int columns, int rows, uint64_t seed) const;
  // The kColumns x kRows tiles of the scenario, poses from the seed given to Load().
  std::vector<bench::SubmapCut> Six() const;
  // Robot of Six()[i]: two tiles each.
  static std::string RobotOf(size_t index);

  // The last robot's odometry frame.
  alignment::Transform T_odom_map() const;
  // A new version of Six().back(): the same frame, its crop a metre longer towards -x.
  bench::SubmapCut NewVersionOfLast() const;
  // Across the two upper right tiles, overlapping both and the new version; a pose of its own.
  bench::SubmapCut Further() const;

 private:
  TidyupScenario(std::unique_ptr<octomap::OcTree> map, uint64_t seed)
      : map_(std::move(map)), seed_(seed) {}
  static bench::TileLayout Layout(int columns, int rows);

  std::unique_ptr<octomap::OcTree> map_;
  uint64_t seed_;
};

}  // namespace atlas::integration
