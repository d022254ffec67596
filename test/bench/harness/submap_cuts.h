// Submaps for the server's end-to-end tests and benchmarks: overlapping tiles cut from one real
// map, each moved into a frame of its own by a seeded random rigid pose, with the truth kept, so
// that what the server works out (edges, poses, merged regions) can be checked against the
// original map.
//
// Thread safety: free functions on values; safe to call concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "bench_rng.h"

namespace atlas::bench {

// A grid of tiles over part of a map; neighbours along x and along y share `overlap` of a tile.
struct TileLayout {
  alignment::Box area;   // map frame, metres: the tiles cover its x-y extent and its z range
  int columns = 3;       // tiles along x, >= 1
  int rows = 2;          // tiles along y, >= 1
  double overlap = 0.4;  // share of a tile's length shared with the next tile on each axis, [0, 1)
};

// The tile boxes, row by row from the lowest y, each row from the lowest x.
std::vector<alignment::Box> TileBoxes(const TileLayout& layout);

// How far a submap's frame is from the map's: any yaw, a small tilt, a shift.
struct RandomPoseParams {
  double max_tilt_deg = 3.0;  // roll and pitch uniform in [-max, max], degrees
  double max_shift = 5.0;     // x and y uniform in [-max, max], metres
  double max_lift = 0.5;      // z uniform in [-max, max], metres
};

// T_map_submap = [Rx(roll) Ry(pitch) Rz(yaw) | shift], yaw uniform over the whole turn.
alignment::Transform RandomRigidPose(const RandomPoseParams& params, Rng& rng);
// The first `count` poses drawn from `seed`, as CutSubmaps() draws them.
std::vector<alignment::Transform> RandomRigidPoses(size_t count, const RandomPoseParams& params,
                                                   uint64_t seed);

struct SubmapCut {
  std::string id;
  alignment::Box crop_map;                // the part of the source map it holds, map frame
  alignment::Transform T_map_submap;      // ground truth
  std::unique_ptr<octomap::OcTree> tree;  // the submap in its own frame
  Eigen::Vector3d centroid_submap;        // mean occupied voxel centre, submap frame, metres
  size_t occupied_voxels = 0;             // at full resolution

  std::string EncodeBinary() const;  // the .bt bytes a robot would upload
};

// Cuts boxes[i] out of `map` as "<id_prefix><i>" and moves it by the i-th pose drawn from `seed`.
std::vector<SubmapCut> CutSubmaps(const octomap::OcTree& map,
                                  const std::vector<alignment::Box>& boxes,
                                  const std::string& id_prefix, const RandomPoseParams& pose,
                                  uint64_t seed);

// The same part of a map in a new frame: for a new version of a submap, or a map moved by a
// pose the caller chose.
SubmapCut CutSubmap(const octomap::OcTree& map, const alignment::Box& crop_map,
                    const std::string& id, const alignment::Transform& T_map_submap);

}  // namespace atlas::bench
