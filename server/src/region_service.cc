#include "atlas/server/region_service.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/server/conversions.h"
#include "atlas/server/graph_model.h"
#include "atlas/server/submap_trees.h"

namespace atlas::server {
namespace {

// A submap that meets the box, with where it lies in the region frame.
struct SelectedSubmap {
  const storage::SubmapRecord* submap = nullptr;
  alignment::Transform T_region_submap = alignment::Transform::Identity();
  alignment::Box bounds_region;  // its stored bounding box moved into the region frame
};

// The submaps the query would merge, and the resolutions that decide its own.
struct RegionPlan {
  const GraphModel::Node* reference = nullptr;
  std::vector<SelectedSubmap> selected;
  // The finest stored resolution among the selected submaps, or among the whole component's
  // when none meets the box (the empty answer takes it).
  double finest_resolution = 0.0;
};

absl::StatusOr<const GraphModel::Node*> FindReference(const GraphModel& graph,
                                                      const std::string& reference_submap_id) {
  if (reference_submap_id.empty()) {
    const GraphModel::ComponentInfo* largest = graph.Largest();
    if (largest == nullptr) return absl::NotFoundError("the atlas has no submaps yet");
    return graph.FindNode(largest->anchor_submap_id);
  }
  const GraphModel::Node* reference = graph.FindNode(reference_submap_id);
  if (reference == nullptr) {
    return absl::NotFoundError(
        absl::StrCat("reference submap '", reference_submap_id, "' not found"));
  }
  return reference;
}

double Finest(double best, double resolution) {
  return resolution > 0 && (best == 0.0 || resolution < best) ? resolution : best;
}

// Selects by the stored bounding box moved into the region frame (cheap: no decoding).
RegionPlan PlanRegion(const GraphModel& graph, const GraphModel::Node& reference,
                      const alignment::Box& box) {
  RegionPlan plan;
  plan.reference = &reference;
  const GraphModel::ComponentInfo* component = graph.FindComponent(reference.component_id);
  const alignment::Transform T_region_component = reference.T_component_submap.inverse();
  double finest_in_component = 0.0;
  for (const std::string& submap_id : component->submap_ids) {
    const GraphModel::Node* node = graph.FindNode(submap_id);
    finest_in_component = Finest(finest_in_component, node->submap.resolution);
    SelectedSubmap part;
    part.submap = &node->submap;
    part.T_region_submap = T_region_component * node->T_component_submap;
    part.bounds_region =
        alignment::TransformBox(part.T_region_submap, BoxFromAxisBox(node->submap.bounding_box));
    if (!part.bounds_region.Intersects(box)) continue;
    plan.finest_resolution = Finest(plan.finest_resolution, node->submap.resolution);
    plan.selected.push_back(part);
  }
  if (plan.selected.empty()) plan.finest_resolution = finest_in_component;
  return plan;
}

// The requested resolution, or the finest stored one; never finer than that (no stored voxel
// has detail below it, and a finer grid multiplies the work by the cube of the ratio).
absl::StatusOr<double> ChooseResolution(const RegionPlan& plan, double requested) {
  if (requested == 0.0) return plan.finest_resolution;
  if (requested < plan.finest_resolution * (1.0 - 1e-9)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "resolution %g m is finer than the finest stored resolution (%g m) of the submaps the "
        "query would merge",
        requested, plan.finest_resolution));
  }
  return requested;
}

// The merged tree holds at most the voxels of every part inside the box, and at most the voxels
// of the box where the parts lie (overlapping parts share voxels).
RegionEstimate EstimateRegion(const RegionPlan& plan, const RegionQuery& query, double resolution) {
  double parts = 0.0;
  alignment::Box hull;
  for (const SelectedSubmap& part : plan.selected) {
    parts += VoxelsMeeting(part.bounds_region, query.box, resolution);
    hull.Extend(part.bounds_region);
  }
  RegionEstimate estimate;
  if (!plan.selected.empty()) {
    estimate.voxels = std::min(parts, VoxelsMeeting(hull, query.box, resolution));
  }
  estimate.reply_bytes = EncodedBytesOfDenseTree(estimate.voxels, query.format);
  return estimate;
}

// What BuildRegion needs for each selected submap: the placed tree at this resolution when the
// cache has it (warm path), else the decoded submap with its transform, queued for placing
// when the whole submap placed stays within the voxel cap. `trees` keeps the trees alive.
struct PartSources {
  LockedDb& db;
  OctreeCache& cache;
  SubmapPlacer* placer;  // null: no placing
  uint64_t max_placed_voxels = 0;
};

absl::StatusOr<std::vector<alignment::RegionPart>> GatherParts(
    const RegionPlan& plan, double resolution, const PartSources& sources,
    std::vector<OctreeCache::TreePtr>* trees) {
  std::vector<alignment::RegionPart> parts;
  trees->reserve(plan.selected.size());
  for (const SelectedSubmap& selected : plan.selected) {
    const storage::SubmapRecord& submap = *selected.submap;
    alignment::RegionPart part;
    part.name = submap.submap_id;
    const std::string variant = PlacementVariant(selected.T_region_submap, resolution);
    if (OctreeCache::TreePtr placed =
            sources.placer != nullptr ? sources.cache.Get(submap.submap_id, submap.version, variant)
                                      : nullptr) {
      trees->push_back(placed);
      part.tree = placed.get();
      part.T_region_submap = alignment::Transform::Identity();
    } else {
      auto tree = LoadSubmapTree(sources.db, sources.cache, submap);
      if (!tree.ok()) {
        if (absl::IsNotFound(tree.status())) {
          return absl::AbortedError(
              absl::StrCat("submap '", submap.submap_id, "' changed during the query; retry"));
        }
        return tree.status();
      }
      trees->push_back(*tree);
      part.tree = tree->get();
      part.T_region_submap = selected.T_region_submap;
      const double placed_voxels =
          VoxelsMeeting(selected.bounds_region, selected.bounds_region, resolution);
      if (sources.placer != nullptr &&
          placed_voxels <= static_cast<double>(sources.max_placed_voxels)) {
        sources.placer->Enqueue(SubmapPlacer::Request{submap.submap_id, submap.version, *tree,
                                                      selected.T_region_submap, resolution});
      }
    }
    parts.push_back(part);
  }
  return parts;
}

}  // namespace

absl::StatusOr<RegionResult> RegionService::Query(const RegionQuery& query,
                                                  const alignment::StopCheck& stop) {
  if (!query.box.IsValid()) return absl::InvalidArgumentError("box is not a valid box");
  if (!std::isfinite(query.resolution) || query.resolution < 0) {
    return absl::InvalidArgumentError("resolution must be a finite number >= 0 (0 = finest)");
  }
  // One published snapshot: the submaps, edges and poses agree with each other.
  absl::StatusOr<std::shared_ptr<const GraphModel>> snapshot = view_.Current(db_);
  if (!snapshot.ok()) return snapshot.status();
  const GraphModel* graph = snapshot->get();
  absl::StatusOr<const GraphModel::Node*> reference =
      FindReference(*graph, query.reference_submap_id);
  if (!reference.ok()) return reference.status();

  // Everything that bounds the work is known from the records, before anything is decoded.
  const RegionPlan plan = PlanRegion(*graph, **reference, query.box);
  absl::StatusOr<double> resolution = ChooseResolution(plan, query.resolution);
  if (!resolution.ok()) return resolution.status();
  if (absl::Status within =
          CheckRegionLimits(EstimateRegion(plan, query, *resolution), params_.limits, *resolution);
      !within.ok()) {
    return within;
  }

  std::vector<OctreeCache::TreePtr> trees;  // keeps the trees alive while the region is built
  const PartSources sources{db_, cache_, params_.place_parts ? &placer_ : nullptr,
                            params_.limits.max_voxels};
  auto parts = GatherParts(plan, *resolution, sources, &trees);
  if (!parts.ok()) return parts.status();

  std::atomic<bool> stopped{false};  // the stop check refused (asked from the build's threads)
  alignment::RegionParams params;
  params.resolution = *resolution;
  params.threads = params_.threads;
  if (stop) {
    params.stop = [&stop, &stopped] {
      absl::Status status = stop();
      if (!status.ok()) stopped = true;
      return status;
    };
  }
  auto region = alignment::BuildRegion(*parts, query.box, params);
  if (!region.ok()) {
    if (stopped) stopped_queries_.fetch_add(1);
    return region.status();
  }

  RegionResult result;
  result.reference_submap_id = plan.reference->submap.submap_id;
  result.component_id = plan.reference->component_id;
  result.submap_ids = region->used_parts;
  result.resolution = region->tree->getResolution();
  result.node_count = region->tree->size();
  result.format = query.format;
  result.bytes = alignment::EncodeOctree(*region->tree, CodecFormat(query.format));
  return result;
}

}  // namespace atlas::server
