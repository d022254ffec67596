#include "atlas/server/region_plan.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "atlas/server/conversions.h"
#include "atlas/server/region_budget.h"
#include "atlas/server/submap_trees.h"

namespace atlas::server {
namespace {

double Finest(double best, double resolution) {
  return resolution > 0 && (best == 0.0 || resolution < best) ? resolution : best;
}

// One selected submap as a BuildRegion part: its placed tree when cached, else the submap moved
// on the fly (and queued for placing when the whole submap placed stays within the cap).
absl::StatusOr<alignment::RegionPart> PartOf(const SelectedSubmap& selected, double resolution,
                                             const PartSources& sources,
                                             std::vector<OctreeCache::TreePtr>* trees) {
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
    return part;
  }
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
  return part;
}

}  // namespace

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

double VoxelsOfParts(const std::vector<SelectedSubmap>& selected, const alignment::Box& box,
                     double resolution) {
  double parts = 0.0;
  for (const SelectedSubmap& part : selected) {
    parts += VoxelsMeeting(part.bounds_region, box, resolution);
  }
  return parts;
}

double EstimateVoxels(const std::vector<SelectedSubmap>& selected, const alignment::Box& box,
                      double resolution) {
  if (selected.empty()) return 0.0;
  alignment::Box hull;
  for (const SelectedSubmap& part : selected) hull.Extend(part.bounds_region);
  return std::min(VoxelsOfParts(selected, box, resolution), VoxelsMeeting(hull, box, resolution));
}

absl::StatusOr<std::vector<alignment::RegionPart>> GatherParts(
    const std::vector<SelectedSubmap>& selected, double resolution, const PartSources& sources,
    std::vector<OctreeCache::TreePtr>* trees) {
  std::vector<alignment::RegionPart> parts;
  trees->reserve(trees->size() + selected.size());
  for (const SelectedSubmap& one : selected) {
    auto part = PartOf(one, resolution, sources, trees);
    if (!part.ok()) return part.status();
    parts.push_back(*part);
  }
  return parts;
}

}  // namespace atlas::server
