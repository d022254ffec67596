// RegionService::QueryGrid: the region's merged tree projected onto a 2D occupancy grid.
#include <cmath>
#include <limits>

#include "absl/strings/str_format.h"
#include "atlas/server/conversions.h"
#include "atlas/server/region_service.h"

namespace atlas::server {
namespace {

absl::Status ValidateBand(const GridQuery& query) {
  if (!query.has_band) return absl::OkStatus();
  if (!std::isfinite(query.band_min_z) || !std::isfinite(query.band_max_z) ||
      query.band_min_z > query.band_max_z) {
    return absl::InvalidArgumentError(
        absl::StrFormat("height band %g .. %g m must be finite with min <= max", query.band_min_z,
                        query.band_max_z));
  }
  if (query.band_min_z < query.box.min.z() || query.band_max_z > query.box.max.z()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("height band %g .. %g m is outside the box's z range %g .. %g m",
                        query.band_min_z, query.band_max_z, query.box.min.z(), query.box.max.z()));
  }
  return absl::OkStatus();
}

// The box cut to the band on z: the part of the region the grid looks at.
alignment::Box BandBox(const GridQuery& query) {
  alignment::Box box = query.box;
  if (query.has_band) {
    box.min.z() = query.band_min_z;
    box.max.z() = query.band_max_z;
  }
  return box;
}

// The selected submaps BuildRegion used, in its order.
std::vector<SelectedSubmap> UsedOnly(const std::vector<SelectedSubmap>& selected,
                                     const std::vector<std::string>& used_ids) {
  std::vector<SelectedSubmap> used;
  for (const std::string& id : used_ids) {
    for (const SelectedSubmap& one : selected) {
      if (one.submap->submap_id == id) used.push_back(one);
    }
  }
  return used;
}

GridSubmap ToGridSubmap(const SelectedSubmap& selected) {
  GridSubmap out;
  out.submap_id = selected.submap->submap_id;
  out.robot_id = selected.submap->robot_id;
  out.T_region_submap = selected.T_region_submap;
  out.bounds_submap = BoxFromAxisBox(selected.submap->bounding_box);
  return out;
}

}  // namespace

absl::StatusOr<GridResult> RegionService::QueryGrid(const GridQuery& query,
                                                    const alignment::StopCheck& stop) {
  if (!query.box.IsValid()) return absl::InvalidArgumentError("box is not a valid box");
  if (absl::Status band = ValidateBand(query); !band.ok()) return band;
  const alignment::Box box = BandBox(query);
  auto planned = Plan(box, query.reference_submap_id, query.resolution);
  if (!planned.ok()) return planned.status();
  const alignment::GridFrame frame = alignment::GridFrameOfBox(box, planned->resolution);
  if (frame.CellCount() == 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the box holds no %g m cell: its x-y extent contains no cell centre", frame.resolution));
  }
  const std::vector<SelectedSubmap>& selected = planned->plan.selected;
  GridEstimate estimate;
  estimate.voxels = query.with_sources ? VoxelsOfParts(selected, box, frame.resolution)
                                       : EstimateVoxels(selected, box, frame.resolution);
  estimate.cells = static_cast<double>(frame.CellCount());
  estimate.reply_bytes = GridReplyBytes(estimate.cells, query.with_heights, query.with_sources);
  if (absl::Status within = CheckGridLimits(estimate, params_.limits, frame.resolution);
      !within.ok()) {
    return within;
  }

  auto region = Build(selected, box, frame.resolution, stop);
  if (!region.ok()) return region.status();
  auto grid = alignment::ProjectColumns(*region->tree, frame, stop);
  if (!grid.ok()) {
    if (!absl::IsInvalidArgument(grid.status())) stopped_queries_.fetch_add(1);
    return grid.status();
  }
  region->tree.reset();  // the per-submap trees below are built one at a time

  GridResult result;
  result.reference_submap_id = planned->plan.reference->submap.submap_id;
  result.component_id = planned->plan.reference->component_id;
  const std::vector<SelectedSubmap> used = UsedOnly(selected, region->used_parts);
  for (const SelectedSubmap& one : used) result.submaps.push_back(ToGridSubmap(one));
  result.grid = std::move(*grid);
  if (query.with_sources) {
    auto sources = TopSources(used, box, frame, stop);
    if (!sources.ok()) return sources.status();
    result.sources = std::move(*sources);
  }
  return result;
}

absl::StatusOr<std::vector<int32_t>> RegionService::TopSources(
    const std::vector<SelectedSubmap>& used, const alignment::Box& box,
    const alignment::GridFrame& frame, const alignment::StopCheck& stop) {
  std::vector<int32_t> sources(frame.CellCount(), -1);
  std::vector<float> best(frame.CellCount(), -std::numeric_limits<float>::infinity());
  for (size_t index = 0; index < used.size(); ++index) {
    auto alone = Build({used[index]}, box, frame.resolution, stop);
    if (!alone.ok()) return alone.status();
    auto grid = alignment::ProjectColumns(*alone->tree, frame, stop);
    if (!grid.ok()) {
      if (!absl::IsInvalidArgument(grid.status())) stopped_queries_.fetch_add(1);
      return grid.status();
    }
    for (size_t cell = 0; cell < sources.size(); ++cell) {
      if (grid->top_z[cell] > best[cell]) {  // NaN (no occupied voxel) never wins
        best[cell] = grid->top_z[cell];
        sources[cell] = static_cast<int32_t>(index);
      }
    }
  }
  return sources;
}

}  // namespace atlas::server
