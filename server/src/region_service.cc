#include "atlas/server/region_service.h"

#include <atomic>
#include <cmath>

#include "atlas/alignment/octree_codec.h"
#include "atlas/server/conversions.h"

namespace atlas::server {

absl::StatusOr<RegionService::Planned> RegionService::Plan(const alignment::Box& box,
                                                           const std::string& reference_submap_id,
                                                           double resolution) {
  if (!box.IsValid()) return absl::InvalidArgumentError("box is not a valid box");
  if (!std::isfinite(resolution) || resolution < 0) {
    return absl::InvalidArgumentError("resolution must be a finite number >= 0 (0 = finest)");
  }
  // One published snapshot: the submaps, edges and poses agree with each other.
  Planned planned;
  absl::StatusOr<std::shared_ptr<const GraphModel>> snapshot = view_.Current(db_);
  if (!snapshot.ok()) return snapshot.status();
  planned.graph = *snapshot;
  absl::StatusOr<const GraphModel::Node*> reference =
      FindReference(*planned.graph, reference_submap_id);
  if (!reference.ok()) return reference.status();
  // Everything that bounds the work is known from the records, before anything is decoded.
  planned.plan = PlanRegion(*planned.graph, **reference, box);
  absl::StatusOr<double> chosen = ChooseResolution(planned.plan, resolution);
  if (!chosen.ok()) return chosen.status();
  planned.resolution = *chosen;
  return planned;
}

absl::StatusOr<alignment::Region> RegionService::Build(const std::vector<SelectedSubmap>& selected,
                                                       const alignment::Box& box, double resolution,
                                                       const alignment::StopCheck& stop) {
  std::vector<OctreeCache::TreePtr> trees;  // keeps the trees alive while the region is built
  const PartSources sources{db_, cache_, params_.place_parts ? &placer_ : nullptr,
                            params_.limits.max_voxels};
  auto parts = GatherParts(selected, resolution, sources, &trees);
  if (!parts.ok()) return parts.status();

  std::atomic<bool> stopped{false};  // the stop check refused (asked from the build's threads)
  alignment::RegionParams params;
  params.resolution = resolution;
  params.threads = params_.threads;
  if (stop) {
    params.stop = [&stop, &stopped] {
      absl::Status status = stop();
      if (!status.ok()) stopped = true;
      return status;
    };
  }
  auto region = alignment::BuildRegion(*parts, box, params);
  if (!region.ok() && stopped) stopped_queries_.fetch_add(1);
  return region;
}

absl::StatusOr<RegionResult> RegionService::Query(const RegionQuery& query,
                                                  const alignment::StopCheck& stop) {
  auto planned = Plan(query.box, query.reference_submap_id, query.resolution);
  if (!planned.ok()) return planned.status();
  RegionEstimate estimate;
  estimate.voxels = EstimateVoxels(planned->plan.selected, query.box, planned->resolution);
  estimate.reply_bytes = EncodedBytesOfDenseTree(estimate.voxels, query.format);
  if (absl::Status within = CheckRegionLimits(estimate, params_.limits, planned->resolution);
      !within.ok()) {
    return within;
  }
  auto region = Build(planned->plan.selected, query.box, planned->resolution, stop);
  if (!region.ok()) return region.status();

  RegionResult result;
  result.reference_submap_id = planned->plan.reference->submap.submap_id;
  result.component_id = planned->plan.reference->component_id;
  result.submap_ids = region->used_parts;
  result.resolution = region->tree->getResolution();
  result.node_count = region->tree->size();
  result.format = query.format;
  result.bytes = alignment::EncodeOctree(*region->tree, CodecFormat(query.format));
  return result;
}

}  // namespace atlas::server
