// Builds one merged octree for an axis-aligned box from several submaps (thesis 9.3.3): only the
// submaps whose transformed bounds meet the box are used, only their nodes inside the box are
// moved by T_region_submap, and all are fused into one tree.
//
// Two kinds of part:
//   - a submap in its own frame: its leaves that can reach the box are moved (resampled) on
//     every query (the cold path);
//   - a placed tree (PlaceSubmap), already moved once into the region frame at the region
//     resolution, passed with T_region_submap = identity: its keys line up with the region's,
//     so its part inside the box is fused node by node at each node's depth, without resampling
//     (the warm path). A placed tree depends only on (submap, version, transform, resolution),
//     never on the box, so a caller may cache it and share it between queries and threads.
// BuildRegion takes the warm path for every part whose tree has the region resolution and whose
// T_region_submap is the identity (to 1e-9), when merging depth-aware; the voxels are then the
// same as the cold path's for the same tree.
//
// Thread safety: free functions, safe to call concurrently (inputs are read only; a placed tree
// may be shared by concurrent queries).
#pragma once

#include <octomap/OcTree.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "atlas/alignment/octree_merge.h"
#include "atlas/alignment/octree_transform.h"

namespace atlas::alignment {

struct RegionPart {
  std::string name;                       // for reporting which parts were used
  const octomap::OcTree* tree = nullptr;  // the submap in its own frame, or a placed tree
  Transform T_region_submap = Transform::Identity();  // identity for a placed tree
};

// Asked during a build (every few thousand voxels, from the build's threads, so it must be
// thread-safe): OK lets the build go on; any other status stops it, and the build frees what it
// made and returns that status.
using StopCheck = std::function<absl::Status()>;

struct RegionParams {
  double resolution = 0.0;  // metres; 0 = the finest resolution among the parts used
  TransformMethod transform = TransformMethod::kFast;
  MergeMethod merge = MergeMethod::kDepthAware;
  // Worker threads (values < 1 count as 1). Each fuses a contiguous run of the used parts; the
  // runs are then fused in order. Log-odds equal the one-thread result's except where a
  // partial sum hit a clamping threshold (clamped fusion depends on the order of the parts).
  int threads = 1;
  StopCheck stop;  // optional: none = the build runs to its end
};

struct Region {
  std::unique_ptr<octomap::OcTree> tree;  // in the region frame, cropped to the box
  std::vector<std::string> used_parts;    // names of the parts that met the box
};

// INVALID_ARGUMENT for an invalid box (min > max, NaN, infinite) or a non-positive resolution;
// the stop check's status when it stopped the build. A box that meets no part gives an empty
// tree at the requested (or finest) resolution.
absl::StatusOr<Region> BuildRegion(const std::vector<RegionPart>& parts, const Box& box_region,
                                   const RegionParams& params = {});

// The whole submap moved into `frame` (usually its component's frame) by T_frame_submap, at
// `resolution` metres (0 = the submap's), with `method`: the tree to pass to BuildRegion as a
// placed part (with T_region_submap = identity when the region frame is that frame and the
// query's resolution is `resolution`). Pruned, with inner occupancy updated.
// INVALID_ARGUMENT for a transform that is not rigid or a negative / non-finite resolution.
absl::StatusOr<std::unique_ptr<octomap::OcTree>> PlaceSubmap(
    const octomap::OcTree& tree_submap, const Transform& T_frame_submap, double resolution = 0.0,
    TransformMethod method = TransformMethod::kFast);

}  // namespace atlas::alignment
