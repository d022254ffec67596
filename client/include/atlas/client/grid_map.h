// A 2D occupancy grid as QueryGrid2D sends it, put back together on the client: the info message
// and the cell layers (cells, each column's top occupied z, the submap that voxel came from),
// checked row by row as they arrive.
//
// Thread safety: value type and free functions; thread-compatible.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "atlas/v1/atlas.pb.h"

namespace atlas::client {

// Cell values on the wire (QueryGrid2D).
enum class GridCellValue : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

struct GridMap {
  v1::GridInfo info;
  std::vector<uint8_t> cells;    // width * height, row 0 at the minimum y, GridCellValue
  std::vector<float> top_z;      // metres; empty unless heights were asked for; NaN = none
  std::vector<int32_t> sources;  // index into info.submaps; empty unless asked for; -1 = none

  int width() const { return static_cast<int>(info.width()); }
  int height() const { return static_cast<int>(info.height()); }
  // Column x (along +x) of row y (along +y).
  size_t Index(int x, int y) const { return static_cast<size_t>(y) * info.width() + x; }
  GridCellValue Cell(int x, int y) const { return static_cast<GridCellValue>(cells[Index(x, y)]); }
};

// Appends the next rows; DATA_LOSS when they are out of order, too many, of the wrong length,
// or carry a cell value or source index that does not exist.
absl::Status AppendGridRows(const v1::GridRows& rows, GridMap& map);

// DATA_LOSS unless every row arrived, with heights and sources when they were asked for.
absl::Status CheckGridComplete(const GridMap& map, bool with_heights, bool with_sources);

}  // namespace atlas::client
