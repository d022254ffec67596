#include "atlas/server/region_budget.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace atlas::server {
namespace {

constexpr double kKeysPerAxis = 65536.0;  // an OctoMap tree has 16 levels of keys
constexpr double kHeaderBytes = 256.0;    // the file's text header, generously

// Encoded bytes per node: .bt keeps 2 bits per child of each inner node (leaves cost nothing of
// their own); .ot keeps a float and a byte of child flags for every node. A dense tree has one
// inner node per 7 leaves (1/8 + 1/64 + ...).
constexpr double kBtBytesPerInnerNode = 2.0;
constexpr double kOtBytesPerNode = 5.0;
constexpr double kInnerNodesPerLeaf = 1.0 / 7.0;

std::string Figure(double value) { return absl::StrFormat("%.3g", value); }

}  // namespace

double VoxelsMeeting(const alignment::Box& a, const alignment::Box& b, double resolution) {
  double voxels = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double low = std::max(a.min[axis], b.min[axis]);
    const double high = std::min(a.max[axis], b.max[axis]);
    if (!(low <= high)) return 0.0;
    // Voxel cubes on this axis that the interval [low, high] meets.
    const double keys = std::floor(high / resolution) - std::floor(low / resolution) + 1.0;
    voxels *= std::min(keys, kKeysPerAxis);
  }
  return voxels;
}

double EncodedBytesOfDenseTree(double voxels, storage::OctreeFileFormat format) {
  const double inner_nodes = voxels * kInnerNodesPerLeaf;
  if (format == storage::OctreeFileFormat::kBt) {
    return kHeaderBytes + kBtBytesPerInnerNode * inner_nodes;
  }
  return kHeaderBytes + kOtBytesPerNode * (voxels + inner_nodes);
}

double GridBytesPerCell(bool with_heights, bool with_sources) {
  return 1.0 + (with_heights ? 4.0 : 0.0) + (with_sources ? 5.0 : 0.0);
}

double GridReplyBytes(double cells, bool with_heights, bool with_sources) {
  return kHeaderBytes + cells * GridBytesPerCell(with_heights, with_sources);
}

absl::Status CheckGridLimits(const GridEstimate& estimate, const RegionLimits& limits,
                             double resolution) {
  RegionEstimate region;
  region.voxels = estimate.voxels;
  if (absl::Status within = CheckRegionLimits(region, limits, resolution); !within.ok()) {
    return within;
  }
  if (estimate.cells > static_cast<double>(limits.max_grid_cells)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("grid query would have ", Figure(estimate.cells), " cells at ",
                     Figure(resolution), " m, above region_max_grid_cells (", limits.max_grid_cells,
                     "): ask for a smaller box or a coarser resolution"));
  }
  if (estimate.reply_bytes > static_cast<double>(limits.max_reply_bytes)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "grid reply would be up to ", Figure(estimate.reply_bytes), " bytes at ",
        Figure(resolution), " m, above region_max_reply_bytes (", limits.max_reply_bytes,
        "): ask for a smaller box, a coarser resolution or fewer layers"));
  }
  return absl::OkStatus();
}

absl::Status CheckRegionLimits(const RegionEstimate& estimate, const RegionLimits& limits,
                               double resolution) {
  if (estimate.voxels > static_cast<double>(limits.max_voxels)) {
    return absl::ResourceExhaustedError(
        absl::StrCat("region query would build up to ", Figure(estimate.voxels), " voxels at ",
                     Figure(resolution), " m, above region_max_voxels (", limits.max_voxels,
                     "): ask for a smaller box or a coarser resolution"));
  }
  if (estimate.reply_bytes > static_cast<double>(limits.max_reply_bytes)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "region reply would be up to ", Figure(estimate.reply_bytes), " bytes at ",
        Figure(resolution), " m, above region_max_reply_bytes (", limits.max_reply_bytes,
        "): ask for a smaller box, a coarser resolution or the .bt format"));
  }
  return absl::OkStatus();
}

}  // namespace atlas::server
