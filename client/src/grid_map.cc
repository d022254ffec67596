#include "atlas/client/grid_map.h"

#include "absl/strings/str_cat.h"

namespace atlas::client {
namespace {

absl::Status CheckRowsFit(const v1::GridRows& rows, const GridMap& map) {
  const size_t width = map.info.width();
  if (width == 0) return absl::DataLossError("grid rows arrived for a grid without columns");
  if (rows.first_row() * width != map.cells.size()) {
    return absl::DataLossError(absl::StrCat("grid rows start at row ", rows.first_row(),
                                            ", expected row ", map.cells.size() / width));
  }
  const size_t n = rows.cells().size();
  if (n % width != 0 || map.cells.size() + n > width * map.info.height()) {
    return absl::DataLossError(absl::StrCat("grid rows of ", n, " cells do not fit a ", width,
                                            " x ", map.info.height(), " grid"));
  }
  if ((rows.top_z_size() != 0 && static_cast<size_t>(rows.top_z_size()) != n) ||
      (rows.sources_size() != 0 && static_cast<size_t>(rows.sources_size()) != n)) {
    return absl::DataLossError("grid rows carry layers of different lengths");
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status AppendGridRows(const v1::GridRows& rows, GridMap& map) {
  if (absl::Status fits = CheckRowsFit(rows, map); !fits.ok()) return fits;
  for (char c : rows.cells()) {
    const auto value = static_cast<uint8_t>(c);
    if (value > static_cast<uint8_t>(GridCellValue::kOccupied)) {
      return absl::DataLossError(absl::StrCat("grid cell value ", value, " is not 0, 1 or 2"));
    }
    map.cells.push_back(value);
  }
  map.top_z.insert(map.top_z.end(), rows.top_z().begin(), rows.top_z().end());
  for (int32_t source : rows.sources()) {
    if (source < -1 || source >= map.info.submaps_size()) {
      return absl::DataLossError(absl::StrCat("grid source ", source, " names no merged submap"));
    }
    map.sources.push_back(source);
  }
  return absl::OkStatus();
}

absl::Status CheckGridComplete(const GridMap& map, bool with_heights, bool with_sources) {
  const size_t cells = static_cast<size_t>(map.info.width()) * map.info.height();
  if (map.cells.size() != cells) {
    return absl::DataLossError(
        absl::StrCat("the grid stream ended after ", map.cells.size(), " of ", cells, " cells"));
  }
  if ((with_heights && map.top_z.size() != cells) ||
      (with_sources && map.sources.size() != cells)) {
    return absl::DataLossError("the grid stream lacks the heights or sources asked for");
  }
  return absl::OkStatus();
}

}  // namespace atlas::client
