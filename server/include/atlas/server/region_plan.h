// What a region query (octree or 2D grid) merges, decided from the graph snapshot's records
// before anything is decoded: the submaps of the reference's component whose stored bounding
// box, moved into the region frame, meets the box; the resolution; an upper bound of the voxels
// the build can make. Then the trees handed to BuildRegion: the placed tree at the region
// resolution when the cache has it (warm path), else the decoded submap with its transform,
// queued for placing.
//
// Thread safety: free functions over a const snapshot; GatherParts uses the thread-safe cache,
// placer and locked database.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/region_builder.h"
#include "atlas/server/graph_model.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/submap_placer.h"

namespace atlas::server {

// A submap that meets the box, with where it lies in the region frame.
struct SelectedSubmap {
  const storage::SubmapRecord* submap = nullptr;  // points into the snapshot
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

// The reference node: the given submap, or the anchor of the largest component when the id is
// empty. NOT_FOUND for an empty atlas or an unknown id.
absl::StatusOr<const GraphModel::Node*> FindReference(const GraphModel& graph,
                                                      const std::string& reference_submap_id);

// Selects by the stored bounding box moved into the region frame (cheap: no decoding).
RegionPlan PlanRegion(const GraphModel& graph, const GraphModel::Node& reference,
                      const alignment::Box& box);

// The requested resolution (metres), or the finest stored one for 0; INVALID_ARGUMENT when
// finer than that (no stored voxel has detail below it, and a finer grid multiplies the work).
absl::StatusOr<double> ChooseResolution(const RegionPlan& plan, double requested);

// Upper bound of the voxels the merged tree can hold inside `box` at `resolution`: the voxels
// of every part inside the box, and at most the voxels of the box where the parts lie.
double EstimateVoxels(const std::vector<SelectedSubmap>& selected, const alignment::Box& box,
                      double resolution);
// The voxels of every part inside the box, summed: the bound when each part is built alone.
double VoxelsOfParts(const std::vector<SelectedSubmap>& selected, const alignment::Box& box,
                     double resolution);

struct PartSources {
  LockedDb& db;
  OctreeCache& cache;
  SubmapPlacer* placer;  // null: no placing
  uint64_t max_placed_voxels = 0;
};

// The BuildRegion parts for `selected`; `trees` keeps their trees alive. ABORTED when a submap
// was deleted since the snapshot.
absl::StatusOr<std::vector<alignment::RegionPart>> GatherParts(
    const std::vector<SelectedSubmap>& selected, double resolution, const PartSources& sources,
    std::vector<OctreeCache::TreePtr>* trees);

}  // namespace atlas::server
