#include "atlas/server/grid_conversions.h"

#include <algorithm>

#include "atlas/server/conversions.h"
#include "atlas/server/region_budget.h"

namespace atlas::server {

absl::StatusOr<GridQuery> GridQueryFromProto(const v1::QueryGrid2DRequest& request) {
  if (!request.has_box()) return absl::InvalidArgumentError("box is required");
  auto box = BoxFromProto(request.box(), "box");
  if (!box.ok()) return box.status();
  GridQuery query;
  query.box = *box;
  query.reference_submap_id = request.reference_submap_id();
  query.resolution = request.resolution();
  query.has_band = request.has_band();
  query.band_min_z = request.band().min_z();
  query.band_max_z = request.band().max_z();
  query.with_heights = request.with_heights();
  query.with_sources = request.with_sources();
  return query;
}

v1::GridInfo GridInfoToProto(const GridResult& result) {
  const alignment::GridFrame& frame = result.grid.frame;
  v1::GridInfo info;
  info.set_reference_submap_id(result.reference_submap_id);
  info.set_component_id(result.component_id);
  info.set_resolution(frame.resolution);
  info.set_width(static_cast<uint32_t>(frame.width));
  info.set_height(static_cast<uint32_t>(frame.height));
  info.set_origin_x(frame.origin_x);
  info.set_origin_y(frame.origin_y);
  info.set_band_min_z(frame.band_min_z);
  info.set_band_max_z(frame.band_max_z);
  info.set_occupied_cells(result.grid.occupied_cells);
  info.set_free_cells(result.grid.free_cells);
  info.set_unknown_cells(result.grid.unknown_cells);
  for (const GridSubmap& submap : result.submaps) {
    v1::GridSubmap* out = info.add_submaps();
    out->set_submap_id(submap.submap_id);
    out->set_robot_id(submap.robot_id);
    *out->mutable_t_region_submap() = MatrixToProto(submap.T_region_submap.matrix());
    *out->mutable_bounding_box() = BoxToProto(AxisBoxFromBox(submap.bounds_submap));
  }
  return info;
}

int RowsPerMessage(const GridResult& result, const GridQuery& query, size_t message_bytes) {
  const auto per_cell =
      static_cast<size_t>(GridBytesPerCell(query.with_heights, query.with_sources));
  const size_t row_bytes = std::max<size_t>(1, result.grid.frame.width * per_cell);
  return static_cast<int>(std::max<size_t>(1, message_bytes / row_bytes));
}

v1::GridRows GridRowsToProto(const GridResult& result, const GridQuery& query, int first_row,
                             int rows) {
  const alignment::ColumnGrid& grid = result.grid;
  const size_t begin = static_cast<size_t>(first_row) * grid.frame.width;
  const size_t end =
      std::min(grid.cells.size(), begin + static_cast<size_t>(rows) * grid.frame.width);
  v1::GridRows out;
  out.set_first_row(static_cast<uint32_t>(first_row));
  out.mutable_cells()->reserve(end - begin);
  for (size_t i = begin; i < end; ++i)
    out.mutable_cells()->push_back(static_cast<char>(grid.cells[i]));
  if (query.with_heights) {
    out.mutable_top_z()->Add(grid.top_z.begin() + begin, grid.top_z.begin() + end);
  }
  if (query.with_sources && !result.sources.empty()) {
    out.mutable_sources()->Add(result.sources.begin() + begin, result.sources.begin() + end);
  }
  return out;
}

}  // namespace atlas::server
