// Occupancy verification of a pose hypothesis on the octrees, in both directions. Point-distance
// scores cannot tell a true pose from a repeat of the building (field notes in the design
// guide): what can is free space. Among one map's occupied voxels that fall into the other's
// known space, the share on occupied voxels (within one voxel) agrees, the share on free voxels
// conflicts. A hypothesis passes only when both directions agree enough and conflict little.
//
// Scores (AlignResult::scores of the default pipeline):
//   agree_model_in_scene, conflict_model_in_scene   sampled model voxels on scene occupied / free
//   agree_scene_in_model, conflict_scene_in_model   the reverse
//   overlap_model, overlap_scene                    agreeing share of each map's sampled voxels
//   conflict_ratio_model, conflict_ratio_scene      conflict / (agree + conflict)
//   score                                           overlap_model + overlap_scene
//                                                   - weight * (conflict shares)
//
// Thread safety: OccupancyGrid and OccupancyVerifier are immutable after construction; queries
// may run concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "atlas/alignment/verify_params.h"

namespace atlas::alignment {

// Dense 3D grid of the tree's known space at its resolution (coarsened by powers of two when
// it would exceed max_cells). Cells hold bit flags.
class OccupancyGrid {
 public:
  static constexpr uint8_t kFree = 1;
  static constexpr uint8_t kOccupied = 2;
  static constexpr uint8_t kNearOccupied = 4;  // occupied within one cell (26-neighbourhood)

  OccupancyGrid(const octomap::OcTree& tree, double max_cells);

  uint8_t At(const Eigen::Vector3f& p) const {
    const int64_t x = Index(p.x()) - origin_[0], y = Index(p.y()) - origin_[1],
                  z = Index(p.z()) - origin_[2];
    if (x < 0 || y < 0 || z < 0 || x >= dims_[0] || y >= dims_[1] || z >= dims_[2]) return 0;
    return cells_[(static_cast<size_t>(z) * dims_[1] + y) * dims_[0] + x];
  }
  double cell() const { return cell_; }
  size_t size() const { return cells_.size(); }

 private:
  int64_t Index(float v) const {
    const double f = static_cast<double>(v) * inv_cell_;
    const int64_t i = static_cast<int64_t>(f);
    return i - (f < static_cast<double>(i));  // floor, without the library call
  }

  double cell_ = 0.0;
  double inv_cell_ = 0.0;
  int64_t origin_[3] = {0, 0, 0};
  int64_t dims_[3] = {0, 0, 0};
  std::vector<uint8_t> cells_;
};

// One map as the verifier needs it: its grid and a sample of its occupied voxel centres.
struct VerifyMap {
  const OccupancyGrid* grid = nullptr;
  const std::vector<Eigen::Vector3f>* occupied_sample = nullptr;  // map frame
  size_t occupied_total = 0;  // occupied voxels of the whole map (the sample's population)
};

// What VerifyMap points into, owned: built once per map and kept for every hypothesis.
struct VerifyData {
  std::unique_ptr<OccupancyGrid> grid;
  std::vector<Eigen::Vector3f> sample;  // occupied voxel centres, map frame
  size_t occupied_total = 0;

  VerifyMap view() const { return {grid.get(), &sample, occupied_total}; }
};

// `occupied`: the tree's occupied voxel centres, which every caller has already computed.
// MakeVerifyData = MakeVerifySample + MakeVerifyGrid + OrderForLookups; the grid needs only the
// tree, so a caller may build it on another thread.
// The sample in random order (a caller may take a random subset of it as a prefix or by index).
VerifyData MakeVerifySample(const std::vector<Eigen::Vector3f>& occupied,
                            const VerifyParams& params);
// Reorders the sample along a Morton curve: Verify() looks every sample up in a grid of up to
// max_grid_cells bytes, and in curve order the lookups of one pose run through that grid instead
// of jumping across it. The counts do not depend on the order.
void OrderForLookups(VerifyData* data);
std::unique_ptr<OccupancyGrid> MakeVerifyGrid(const octomap::OcTree& tree,
                                              const VerifyParams& params);
VerifyData MakeVerifyData(const octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& occupied,
                          const VerifyParams& params);

struct Verification {
  int agree_ms = 0, conflict_ms = 0;  // model voxels in the scene
  int agree_sm = 0, conflict_sm = 0;  // scene voxels in the model
  int sampled_m = 0, sampled_s = 0;
  double overlap_model = 0, overlap_scene = 0;
  double conflict_ratio_model = 0, conflict_ratio_scene = 0;
  double score = 0;
  bool passes = false;
  std::string failure;  // why it does not pass (empty when it passes)

  void ExportScores(std::map<std::string, double>* scores) const;
};

class OccupancyVerifier {
 public:
  explicit OccupancyVerifier(VerifyParams params) : params_(params) {}

  Verification Verify(const VerifyMap& scene, const VerifyMap& model,
                      const Eigen::Isometry3d& T_scene_model) const;

  const VerifyParams& params() const { return params_; }

 private:
  VerifyParams params_;
};

}  // namespace atlas::alignment
