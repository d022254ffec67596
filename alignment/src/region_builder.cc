#include "atlas/alignment/region_builder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "absl/strings/str_cat.h"
#include "octree_nodes.h"

namespace atlas::alignment {
namespace {

absl::Status ValidateBox(const Box& box) {
  if (box.min.array().isNaN().any() || box.max.array().isNaN().any()) {
    return absl::InvalidArgumentError("box has NaN");
  }
  if (!box.min.allFinite() || !box.max.allFinite()) {
    return absl::InvalidArgumentError("box is not finite");
  }
  static constexpr char kAxes[] = {'x', 'y', 'z'};
  for (int a = 0; a < 3; ++a) {
    if (box.min[a] > box.max[a]) {
      return absl::InvalidArgumentError(
          absl::StrCat("box min > max on ", std::string(1, kAxes[a])));
    }
  }
  return absl::OkStatus();
}

// A part already in the region frame on the region's grid (a placed tree): its keys are the
// region's keys, so it is fused node by node without resampling.
bool IsPlaced(const RegionPart& part, double resolution) {
  const double res = part.tree->getResolution();
  if (std::abs(res - resolution) > 1e-9 * resolution) return false;
  return (part.T_region_submap.matrix() - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff() <=
         1e-9;
}

// The caller's stop check shared by the workers: the first refusal is kept and stops them all.
class StopLatch {
 public:
  explicit StopLatch(const StopCheck& check) : check_(check) {}

  bool Stopped() {
    if (stopped_.load(std::memory_order_relaxed)) return true;
    if (!check_) return false;
    absl::Status status = check_();
    if (status.ok()) return false;
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.ok()) status_ = std::move(status);
    stopped_ = true;
    return true;
  }
  absl::Status status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
  }

 private:
  const StopCheck& check_;
  std::atomic<bool> stopped_{false};
  mutable std::mutex mutex_;
  absl::Status status_;
};

// What one worker builds from its share of the parts. Not finalised (inner occupancy stale, not
// pruned) unless it is a single moved part, which TransformOctree finalised.
struct Partial {
  std::unique_ptr<octomap::OcTree> tree;
  bool finalised = false;
};

// Fuses one part into a worker's tree. Read only, shared by the workers.
class PartFuser {
 public:
  PartFuser(const Box& box_region, double resolution, const RegionParams& params, StopLatch& stop)
      : box_region_(box_region),
        resolution_(resolution),
        params_(params),
        stop_(stop),
        box_keys_(internal::KeysWithCentreInside(resolution, box_region)) {}

  void Add(const RegionPart& part, Partial& acc) const {
    if (params_.merge == MergeMethod::kDepthAware && IsPlaced(part, resolution_)) {
      // Warm path: whole subtrees inside the box are copied (or fused) at their depth; only
      // nodes crossing the box faces are descended. The box keeps the voxels whose centre is
      // inside, as the cold path's crop does.
      if (acc.tree == nullptr) {
        acc.tree = std::make_unique<octomap::OcTree>(resolution_);
        internal::CopyOccupancyParams(*part.tree, *acc.tree);
      }
      internal::MergeNodesInBox(*part.tree, *acc.tree, box_keys_);
      acc.finalised = false;
      return;
    }
    // Cold path: only the part's leaves that can reach the box are visited (crop mapped back
    // into the submap frame inside TransformOctree).
    OctreeTransformParams transform;
    transform.method = params_.transform;
    transform.resolution = resolution_;
    transform.crop_dst = &box_region_;
    transform.stop_requested = [this] { return stop_.Stopped(); };
    std::unique_ptr<octomap::OcTree> moved =
        TransformOctree(*part.tree, part.T_region_submap, transform);
    if (moved == nullptr) return;  // stopped
    if (acc.tree == nullptr) {
      acc.tree = std::move(moved);
      acc.finalised = true;
      return;
    }
    // All parts were moved to the same resolution; finalised once at the end, not per part.
    // The moved part is a temporary: depth-aware fusion moves its subtrees that meet unknown
    // region space instead of copying them (node creation dominates the query's cost).
    if (params_.merge == MergeMethod::kDepthAware) {
      internal::MergeNodesIntoConsuming(*moved, *acc.tree);
    } else {
      internal::MergeNodesInto(*moved, *acc.tree, internal::MergeKind::kFast);
    }
    acc.finalised = false;
  }

 private:
  const Box& box_region_;
  double resolution_;
  const RegionParams& params_;
  StopLatch& stop_;
  internal::KeyBox box_keys_;
};

}  // namespace

absl::StatusOr<Region> BuildRegion(const std::vector<RegionPart>& parts, const Box& box_region,
                                   const RegionParams& params) {
  absl::Status box_status = ValidateBox(box_region);
  if (!box_status.ok()) return box_status;
  if (!(params.resolution >= 0.0) || !std::isfinite(params.resolution)) {
    return absl::InvalidArgumentError(
        absl::StrCat("region resolution must be >= 0 (0 = finest part), got ", params.resolution));
  }

  // Thesis 9.3.3: a part is used only when its known space, moved into the region frame, meets
  // the box. The bounds walk skips every subtree already inside the bounds, so it is cheap.
  std::vector<const RegionPart*> used;
  double finest_all = std::numeric_limits<double>::infinity();
  double finest_used = std::numeric_limits<double>::infinity();
  for (const RegionPart& part : parts) {
    if (part.tree == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("region part '", part.name, "' has no tree"));
    }
    if (!IsRigidTransform(part.T_region_submap.matrix())) {
      return absl::InvalidArgumentError(
          absl::StrCat("region part '", part.name, "' has a transform that is not rigid"));
    }
    const double res = part.tree->getResolution();
    finest_all = std::min(finest_all, res);
    const Box bounds_submap = internal::KnownBounds(*part.tree);
    if (bounds_submap.Empty()) continue;
    if (!TransformBox(part.T_region_submap, bounds_submap).Intersects(box_region)) continue;
    used.push_back(&part);
    finest_used = std::min(finest_used, res);
  }

  double resolution = params.resolution;
  if (resolution == 0.0) resolution = used.empty() ? finest_all : finest_used;
  if (!std::isfinite(resolution)) {
    return absl::InvalidArgumentError(
        "region resolution is 0 (finest part) but there are no parts to take it from");
  }

  Region region;
  for (const RegionPart* part : used) region.used_parts.push_back(part->name);

  // Each worker (worker 0 is this thread) fuses a contiguous run of the parts, in order, into
  // its own tree, so no tree is shared between threads; the runs are then fused in order. The
  // sums are the sequential ones bracketed per run: equal unless a partial sum was clamped
  // (clamped addition is not associative), as any other order of the parts would be.
  StopLatch stop(params.stop);
  const PartFuser fuser(box_region, resolution, params, stop);
  const size_t workers = std::max<size_t>(
      1, std::min<size_t>(static_cast<size_t>(std::max(1, params.threads)), used.size()));
  std::vector<Partial> partials(workers);
  auto work = [&](size_t w) {
    const size_t begin = used.size() * w / workers, end = used.size() * (w + 1) / workers;
    for (size_t i = begin; i < end && !stop.Stopped(); ++i) fuser.Add(*used[i], partials[w]);
  };
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  for (size_t w = 1; w < workers; ++w) threads.emplace_back(work, w);
  work(0);
  for (std::thread& thread : threads) thread.join();
  if (stop.Stopped()) return stop.status();  // the partials free their trees

  // The workers' trees fused depth-aware into the first; they are temporaries, so their
  // subtrees meeting unknown space are moved, not copied.
  Partial& result = partials[0];
  for (size_t w = 1; w < workers; ++w) {
    if (stop.Stopped()) return stop.status();
    if (partials[w].tree == nullptr) continue;
    if (result.tree == nullptr) {
      result = std::move(partials[w]);
      continue;
    }
    internal::MergeNodesIntoConsuming(*partials[w].tree, *result.tree);
    result.finalised = false;
    partials[w].tree.reset();
  }
  if (result.tree == nullptr) {
    region.tree = std::make_unique<octomap::OcTree>(resolution);
    return region;
  }
  if (stop.Stopped()) return stop.status();
  // Inner occupancy and pruning once, for all parts.
  if (!result.finalised) internal::UpdateInnerAndPrune(*result.tree);
  region.tree = std::move(result.tree);
  return region;
}

absl::StatusOr<std::unique_ptr<octomap::OcTree>> PlaceSubmap(const octomap::OcTree& tree_submap,
                                                             const Transform& T_frame_submap,
                                                             double resolution,
                                                             TransformMethod method) {
  if (!IsRigidTransform(T_frame_submap.matrix())) {
    return absl::InvalidArgumentError("placement transform is not rigid");
  }
  if (!(resolution >= 0.0) || !std::isfinite(resolution)) {
    return absl::InvalidArgumentError(
        absl::StrCat("placement resolution must be >= 0 (0 = the submap's), got ", resolution));
  }
  OctreeTransformParams transform;
  transform.method = method;
  transform.resolution = resolution;
  return TransformOctree(tree_submap, T_frame_submap, transform);
}

}  // namespace atlas::alignment
