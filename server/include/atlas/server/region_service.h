// Region maps on demand (thesis section 9.3.3): for an axis-aligned box in the frame of a
// reference submap, take the submaps of its component whose transformed bounding box meets the
// box, move only their nodes inside the box by the graph's transforms and fuse them into one
// octree (atlas::alignment::BuildRegion), then encode it. Submaps already placed in the region
// frame at the region resolution (SubmapPlacer, through the cache) take BuildRegion's warm path;
// the others are moved on the fly and queued for placing, so a repeated query gets faster.
// The same merged tree, projected onto the x-y plane in a height band, answers 2D occupancy
// grid queries (QueryGrid; alignment/grid_projection.h), optionally with each cell's highest
// occupied voxel and the submap it came from (for pictures of who saw what).
// Every query is bounded before work starts (region_budget.h), and a stop check (client gone,
// deadline passed, server stopping) ends the work under way.
//
// Thread safety: thread-safe (reads the coordinator's published graph snapshot, AtlasView).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/grid_projection.h"
#include "atlas/alignment/region_builder.h"
#include "atlas/server/atlas_view.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/region_budget.h"
#include "atlas/server/region_plan.h"
#include "atlas/server/submap_placer.h"
#include "atlas/storage/records.h"

namespace atlas::server {

struct RegionQuery {
  alignment::Box box;               // in the reference submap's frame, valid
  std::string reference_submap_id;  // empty = anchor of the largest component
  double resolution = 0.0;  // metres; 0 = finest among the merged submaps, never finer than it
  storage::OctreeFileFormat format = storage::OctreeFileFormat::kBt;
};

struct RegionResult {
  std::string reference_submap_id;
  std::string component_id;
  std::vector<std::string> submap_ids;  // the submaps that met the box and were merged
  double resolution = 0.0;
  uint64_t node_count = 0;
  storage::OctreeFileFormat format = storage::OctreeFileFormat::kBt;
  std::string bytes;  // the merged octree file
};

struct GridQuery {
  alignment::Box box;               // in the reference submap's frame, valid
  std::string reference_submap_id;  // empty = anchor of the largest component
  double resolution = 0.0;          // metres per cell; 0 = finest among the merged submaps
  bool has_band = false;            // false: the band is the box's z range
  double band_min_z = 0.0;          // metres, within the box's z range
  double band_max_z = 0.0;          // metres
  bool with_heights = false;        // the reply carries each cell's top occupied z
  bool with_sources = false;        // ... and which submap that voxel came from
};

// A merged submap as the grid's pictures need it.
struct GridSubmap {
  std::string submap_id;
  std::string robot_id;
  alignment::Transform T_region_submap = alignment::Transform::Identity();
  alignment::Box bounds_submap;  // its stored bounding box, in its own frame
};

struct GridResult {
  std::string reference_submap_id;
  std::string component_id;
  std::vector<GridSubmap> submaps;  // the submaps that met the box and were merged
  alignment::ColumnGrid grid;       // cells and each column's top occupied z
  // With with_sources: per cell, the index into `submaps` of the submap whose own occupied
  // voxel is highest in the column (first one on ties), -1 where none has one.
  std::vector<int32_t> sources;
};

class RegionService {
 public:
  struct Params {
    int threads = 1;          // threads fusing the parts of one query
    bool place_parts = true;  // cache submaps placed in region frames (the warm path)
    RegionLimits limits;      // what one query may build and return
  };
  RegionService(LockedDb& db, OctreeCache& cache, AtlasView& view, const Params& params)
      : db_(db),
        cache_(cache),
        view_(view),
        params_(params),
        placer_(cache, SubmapPlacer::Params{}) {}

  // NOT_FOUND for an empty atlas or an unknown reference; INVALID_ARGUMENT for a bad box or
  // resolution (finer than the finest stored submap it would merge); RESOURCE_EXHAUSTED when
  // the estimate is above the limits; the stop check's status when it stopped the query.
  absl::StatusOr<RegionResult> Query(const RegionQuery& query,
                                     const alignment::StopCheck& stop = {});

  // The grid of the box's voxel columns at the region resolution, in the band. Errors as Query's,
  // and INVALID_ARGUMENT for a band that is empty, NaN or outside the box's z range or a box
  // that holds no cell; RESOURCE_EXHAUSTED also for too many cells or reply bytes.
  absl::StatusOr<GridResult> QueryGrid(const GridQuery& query,
                                       const alignment::StopCheck& stop = {});

  // Queries stopped by their stop check since start (for tests and the log).
  uint64_t stopped_queries() const { return stopped_queries_.load(); }

  // Waits until the submaps queued for placing are placed (tests, benchmarks).
  void WaitForPlacements() { placer_.WaitIdle(); }

 private:
  // The snapshot a query reads and what it would merge, at its resolution.
  struct Planned {
    std::shared_ptr<const GraphModel> graph;  // keeps the plan's records alive
    RegionPlan plan;
    double resolution = 0.0;
  };
  absl::StatusOr<Planned> Plan(const alignment::Box& box, const std::string& reference_submap_id,
                               double resolution);
  // BuildRegion over `selected`, counting a stop.
  absl::StatusOr<alignment::Region> Build(const std::vector<SelectedSubmap>& selected,
                                          const alignment::Box& box, double resolution,
                                          const alignment::StopCheck& stop);
  // Per cell, the submap whose own top occupied voxel is highest (built one submap at a time).
  absl::StatusOr<std::vector<int32_t>> TopSources(const std::vector<SelectedSubmap>& used,
                                                  const alignment::Box& box,
                                                  const alignment::GridFrame& frame,
                                                  const alignment::StopCheck& stop);

  LockedDb& db_;
  OctreeCache& cache_;
  AtlasView& view_;
  const Params params_;
  SubmapPlacer placer_;
  std::atomic<uint64_t> stopped_queries_{0};
};

}  // namespace atlas::server
