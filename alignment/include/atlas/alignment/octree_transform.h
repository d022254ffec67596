// Moving an octree by a rigid transform (thesis section 8.6).
//
//   kExact: inverse mapping: every output voxel looks up its source position and takes the
//           trilinear interpolation of the source log-odds (unknown stays unknown).
//   kFast:  leaf by leaf: each source leaf (pruned leaves included, at their full volume) is
//           moved and written into the output at the output resolution.
//
// Thread safety: free functions, safe to call concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <functional>
#include <memory>

#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"

namespace atlas::alignment {

enum class TransformMethod { kFast, kExact };

struct OctreeTransformParams {
  TransformMethod method = TransformMethod::kFast;
  double resolution = 0.0;        // output voxel edge, metres; 0 = the source's
  const Box* crop_dst = nullptr;  // optional: keep only output voxels inside this box (dst frame)
  // Optional: asked every few thousand voxels; once it answers true the transform gives up.
  // Called from the calling thread only.
  std::function<bool()> stop_requested;
};

// Returns the source tree moved into frame dst: out(p_dst) = src(T_dst_src^-1 * p_dst).
// The result is pruned and has its inner occupancy updated. Null when stop_requested answered
// true (what was built is freed).
std::unique_ptr<octomap::OcTree> TransformOctree(const octomap::OcTree& src,
                                                 const Transform& T_dst_src,
                                                 const OctreeTransformParams& params = {});

}  // namespace atlas::alignment
