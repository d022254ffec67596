// Bounds a region query before any octree is decoded or moved. The voxels a query can produce are
// estimated from the stored bounding boxes of the submaps that meet the box (each moved into the
// region frame and cut by the box) at the region resolution; the reply's bytes from those voxels
// as a dense tree in the requested format. Both are upper bounds of what the build can create,
// so a query within the caps cannot grow the server beyond them, whatever the maps hold.
//
// Thread safety: value types and free functions; thread-compatible.
#pragma once

#include <cstdint>

#include "absl/status/status.h"
#include "atlas/alignment/box.h"
#include "atlas/storage/records.h"

namespace atlas::server {

struct RegionLimits {
  uint64_t max_voxels = 40'000'000;         // voxels at the region resolution, over all parts
  uint64_t max_reply_bytes = 256ull << 20;  // encoded region octree or grid reply, bytes
  uint64_t max_grid_cells = 25'000'000;     // cells of one 2D grid
};

struct RegionEstimate {
  double voxels = 0.0;       // voxels whose cube meets a part's moved bounds inside the box
  double reply_bytes = 0.0;  // the encoded octree if every such voxel were a leaf
};

// Voxels of edge `resolution` (metres) whose cube meets both boxes: 0 when they do not meet, at
// most the 65536 keys per axis an octree has.
double VoxelsMeeting(const alignment::Box& a, const alignment::Box& b, double resolution);

// Bytes of a tree with `voxels` leaves at full depth, densely packed, encoded as `format`.
double EncodedBytesOfDenseTree(double voxels, storage::OctreeFileFormat format);

// RESOURCE_EXHAUSTED naming the estimate, the cap's config key and its value when the estimate
// is above a cap; `resolution` (metres) is quoted in the message.
absl::Status CheckRegionLimits(const RegionEstimate& estimate, const RegionLimits& limits,
                               double resolution);

struct GridEstimate {
  double voxels = 0.0;       // voxels the merged tree (or the per-submap trees) can hold
  double cells = 0.0;        // grid cells
  double reply_bytes = 0.0;  // the grid's layers on the wire
};

// Wire bytes of one grid cell at most: 1, 4 more with heights (float), up to 5 more with sources
// (zigzag varint); and of a whole grid reply of `cells`.
double GridBytesPerCell(bool with_heights, bool with_sources);
double GridReplyBytes(double cells, bool with_heights, bool with_sources);

// As CheckRegionLimits, for a grid query (voxels, then cells, then reply bytes).
absl::Status CheckGridLimits(const GridEstimate& estimate, const RegionLimits& limits,
                             double resolution);

}  // namespace atlas::server
