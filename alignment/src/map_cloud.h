// Working clouds for the default pipeline: occupied voxels downsampled to one centroid per cell
// (with PCA normals), and free space sampled on a coarse grid. Private to the library.
//
// Thread safety: free functions, safe to call concurrently (inputs are read only).
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

namespace atlas::alignment {

struct SurfaceCloud {
  std::vector<Eigen::Vector3f> points;   // cell centroids, metres, frame of the holder
  std::vector<Eigen::Vector3f> normals;  // unit; zero where the neighbourhood is degenerate
  double resolution = 0.0;               // cell edge, metres
};

// Occupied voxel centres at the tree's resolution (pruned leaves expanded).
std::vector<Eigen::Vector3f> OccupiedVoxelCentres(const octomap::OcTree& tree);

// One centroid per occupied cell of edge `cell` (metres).
std::vector<Eigen::Vector3f> VoxelDownsample(const std::vector<Eigen::Vector3f>& points,
                                             double cell);

// Reorders `points` along a Morton (Z-order) curve over cells of edge `cell` (metres): points
// near each other in space end up near each other in the vector, so lookups of the points in
// order, even after a rigid motion, touch memory in runs instead of at random. Only the order
// depends on the cell; the default is finer than any grid or hash cell that matters.
inline constexpr double kMortonCell = 0.1;  // metres
void SortAlongMortonCurve(std::vector<Eigen::Vector3f>* points, double cell = kMortonCell);

// PCA normals from the neighbours within `radius` (metres). A normal is left zero when fewer
// than `min_neighbours` are found or the neighbourhood is not planar (a line or a blob).
// Normals are not oriented (sign is arbitrary).
std::vector<Eigen::Vector3f> EstimateNormals(const std::vector<Eigen::Vector3f>& points,
                                             double radius, int min_neighbours, int threads);

// `count` free samples one above the other: first, first + (0, 0, rise), ...
struct FreeRun {
  Eigen::Vector3f first;
  float rise = 0.0f;  // metres
  int count = 1;
  Eigen::Vector3f Sample(int k) const { return first + Eigen::Vector3f(0, 0, rise * k); }
};

// Free space sampled every `cell` metres (one sample per cell covered by a free leaf), each
// sample passed to `visit` once, in leaf order, gathered into vertical runs where a leaf spans
// several cells (most of a large outdoor map's free space: far fewer calls).
void ForEachFreeRun(const octomap::OcTree& tree, double cell,
                    const std::function<void(const FreeRun&)>& visit);
// The same samples in one vector.
std::vector<Eigen::Vector3f> FreeSamples(const octomap::OcTree& tree, double cell);

// Integer cell coordinates packed into one key (21 bits per axis, offset so negatives work).
inline uint64_t PackCell(int64_t x, int64_t y, int64_t z) {
  constexpr int64_t kOffset = 1 << 20;
  return (static_cast<uint64_t>(x + kOffset) << 42) | (static_cast<uint64_t>(y + kOffset) << 21) |
         static_cast<uint64_t>(z + kOffset);
}

}  // namespace atlas::alignment
