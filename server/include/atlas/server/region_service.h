// Region maps on demand (thesis section 9.3.3): for an axis-aligned box in the frame of a
// reference submap, take the submaps of its component whose transformed bounding box meets the
// box, move only their nodes inside the box by the graph's transforms and fuse them into one
// octree (atlas::alignment::BuildRegion), then encode it. Submaps already placed in the region
// frame at the region resolution (SubmapPlacer, through the cache) take BuildRegion's warm path;
// the others are moved on the fly and queued for placing, so a repeated query gets faster.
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
#include "atlas/alignment/region_builder.h"
#include "atlas/server/atlas_view.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/region_budget.h"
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

  // Queries stopped by their stop check since start (for tests and the log).
  uint64_t stopped_queries() const { return stopped_queries_.load(); }

  // Waits until the submaps queued for placing are placed (tests, benchmarks).
  void WaitForPlacements() { placer_.WaitIdle(); }

 private:
  LockedDb& db_;
  OctreeCache& cache_;
  AtlasView& view_;
  const Params params_;
  SubmapPlacer placer_;
  std::atomic<uint64_t> stopped_queries_{0};
};

}  // namespace atlas::server
