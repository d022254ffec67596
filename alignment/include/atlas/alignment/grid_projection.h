// Projects an octree onto a 2D occupancy grid in the x-y plane: each cell is one voxel column of
// the tree (the grid has the tree's resolution, its cells are the tree's keys), limited to a
// height band. A cell is occupied when an occupied voxel of its column lies in the band, free
// when the band holds free voxels there and no occupied one, unknown otherwise: the three stay
// apart, as a navigation map needs. Only voxels whose centre lies inside the band count, as
// BuildRegion's crop keeps the voxels whose centre lies inside its box.
//
// Thread safety: free functions; the tree must not be modified during a projection.
#pragma once

#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/region_builder.h"

namespace atlas::alignment {

enum class GridCell : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// Where a grid lies: cell (i, j) spans x in origin_x + [i, i + 1) * resolution and y likewise.
struct GridFrame {
  double resolution = 0.0;  // metres per cell
  double origin_x = 0.0;    // metres: minimum corner of cell (0, 0)
  double origin_y = 0.0;    // metres
  int width = 0;            // cells along x
  int height = 0;           // cells along y
  double band_min_z = 0.0;  // metres: voxels whose centre lies in [band_min_z, band_max_z] count
  double band_max_z = 0.0;  // metres

  size_t CellCount() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
};

// The voxel columns (at `resolution`, metres) whose centre lies inside the box's x-y extent, with
// the box's z range as the band. Width or height 0 when no voxel centre lies inside.
GridFrame GridFrameOfBox(const Box& box, double resolution);

struct ColumnGrid {
  GridFrame frame;
  std::vector<GridCell> cells;  // CellCount(), row by row from row 0 at origin_y (minimum y)
  std::vector<float> top_z;     // metres: centre of the highest occupied voxel; NaN where none
  size_t occupied_cells = 0;
  size_t free_cells = 0;
  size_t unknown_cells = 0;
};

// INVALID_ARGUMENT when the tree's resolution is not the frame's or the frame is empty or
// inverted; the stop check's status when it stopped the projection (asked every few thousand
// leaves).
absl::StatusOr<ColumnGrid> ProjectColumns(const octomap::OcTree& tree, const GridFrame& frame,
                                          const StopCheck& stop = {});

}  // namespace atlas::alignment
