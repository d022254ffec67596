#include "atlas/alignment/grid_projection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "octree_nodes.h"

namespace atlas::alignment {
namespace {

int KeyOf(double corner, double resolution) {
  return static_cast<int>(std::lround(corner / resolution)) + internal::kKeyOrigin;
}

absl::Status ValidateFrame(const octomap::OcTree& tree, const GridFrame& frame) {
  if (!(frame.resolution > 0.0) || !std::isfinite(frame.resolution)) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid resolution must be a finite number > 0, got ", frame.resolution));
  }
  if (std::abs(tree.getResolution() - frame.resolution) > 1e-9 * frame.resolution) {
    return absl::InvalidArgumentError(absl::StrCat("grid resolution ", frame.resolution,
                                                   " m is not the tree's (", tree.getResolution(),
                                                   " m)"));
  }
  if (frame.width < 1 || frame.height < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid has no cells (", frame.width, " x ", frame.height, ")"));
  }
  if (!(frame.band_min_z <= frame.band_max_z)) {
    return absl::InvalidArgumentError(absl::StrCat("height band ", frame.band_min_z, " .. ",
                                                   frame.band_max_z, " m is empty or NaN"));
  }
  return absl::OkStatus();
}

// The tree keys the grid covers: its columns, and the band's voxels on z.
internal::KeyBox KeysOfFrame(const GridFrame& frame) {
  internal::KeyBox keys;
  keys.min[0] = KeyOf(frame.origin_x, frame.resolution);
  keys.min[1] = KeyOf(frame.origin_y, frame.resolution);
  keys.max[0] = keys.min[0] + frame.width - 1;
  keys.max[1] = keys.min[1] + frame.height - 1;
  Box band;  // on x and y, any range that holds one voxel centre
  band.min = Eigen::Vector3d(0, 0, frame.band_min_z);
  band.max = Eigen::Vector3d(frame.resolution, frame.resolution, frame.band_max_z);
  const internal::KeyBox band_keys = internal::KeysWithCentreInside(frame.resolution, band);
  keys.min[2] = band_keys.min[2];
  keys.max[2] = band_keys.max[2];
  return keys;
}

void CountCells(ColumnGrid& grid) {
  for (GridCell cell : grid.cells) {
    if (cell == GridCell::kOccupied) {
      ++grid.occupied_cells;
    } else if (cell == GridCell::kFree) {
      ++grid.free_cells;
    } else {
      ++grid.unknown_cells;
    }
  }
}

}  // namespace

GridFrame GridFrameOfBox(const Box& box, double resolution) {
  GridFrame frame;
  frame.resolution = resolution;
  frame.band_min_z = box.min.z();
  frame.band_max_z = box.max.z();
  Box columns = box;  // the columns only: on z, any range that holds one voxel centre
  columns.min.z() = 0.0;
  columns.max.z() = resolution;
  const internal::KeyBox keys = internal::KeysWithCentreInside(resolution, columns);
  if (keys.Empty()) return frame;
  frame.origin_x = (keys.min[0] - internal::kKeyOrigin) * resolution;
  frame.origin_y = (keys.min[1] - internal::kKeyOrigin) * resolution;
  frame.width = keys.max[0] - keys.min[0] + 1;
  frame.height = keys.max[1] - keys.min[1] + 1;
  return frame;
}

absl::StatusOr<ColumnGrid> ProjectColumns(const octomap::OcTree& tree, const GridFrame& frame,
                                          const StopCheck& stop) {
  if (absl::Status valid = ValidateFrame(tree, frame); !valid.ok()) return valid;
  ColumnGrid grid;
  grid.frame = frame;
  grid.cells.assign(frame.CellCount(), GridCell::kUnknown);
  grid.top_z.assign(frame.CellCount(), std::numeric_limits<float>::quiet_NaN());
  const internal::KeyBox keys = KeysOfFrame(frame);
  absl::Status stopped;
  std::function<bool()> request;  // outlives the poller, which keeps a reference
  if (stop) {
    request = [&] {
      stopped = stop();
      return !stopped.ok();
    };
  }
  internal::StopPoller poller(request);
  internal::ForEachLeaf(
      tree, &keys, [&](const octomap::OcTreeNode& node, const std::array<int, 3>& base, int depth) {
        if (poller.Stop()) return;
        const int size = internal::NodeSize(depth);
        const bool occupied = tree.isNodeOccupied(node);
        // The leaf's highest voxel inside the band.
        const float top = static_cast<float>(
            internal::KeyToCoord(frame.resolution, std::min(base[2] + size - 1, keys.max[2])));
        const int y1 = std::min(base[1] + size - 1, keys.max[1]);
        const int x1 = std::min(base[0] + size - 1, keys.max[0]);
        for (int ky = std::max(base[1], keys.min[1]); ky <= y1; ++ky) {
          const size_t row = static_cast<size_t>(ky - keys.min[1]) * frame.width;
          for (int kx = std::max(base[0], keys.min[0]); kx <= x1; ++kx) {
            const size_t i = row + (kx - keys.min[0]);
            if (occupied) {
              grid.cells[i] = GridCell::kOccupied;
              if (!(grid.top_z[i] >= top)) grid.top_z[i] = top;  // NaN compares false
            } else if (grid.cells[i] == GridCell::kUnknown) {
              grid.cells[i] = GridCell::kFree;
            }
          }
        }
      });
  if (poller.stopped()) return stopped;
  CountCells(grid);
  return grid;
}

}  // namespace atlas::alignment
