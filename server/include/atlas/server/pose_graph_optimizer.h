// Pose-graph optimisation of one component of the atlas: the submap poses that agree best with
// all of the component's usable edges, cycles included, instead of the spanning tree's (which
// uses each edge on its own and lets errors pile up along a path).
//
// Each edge (from, to, T_from_to) contributes the residual r = L (w; t) of the estimated
// T_from_to against the stored one, in the from frame: w is the rotation vector and t the
// displacement of the to-submap's box centre (so a rotation costs its lever arm where the map's
// data is, not at a frame origin far away), and L^T L is the edge's conditioned information
// (edge_information.h). The loss is Cauchy on the whitened residual, so one wrong edge cannot
// drag the rest far; the anchor stays fixed.
//
// Cycle consistency: after a solve, an edge whose residual exceeds the suspect thresholds is
// left out and the component solved again, worst first (ties go to the weaker edge), until every
// remaining edge agrees. Such an edge is *suspect*. Pinned and manual edges (an admin's word) are
// never suspect, and neither is an edge whose removal would split the component: without a
// cycle through it nothing disagrees with it.
//
// Thread safety: free functions over values; thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/server/graph_model.h"
#include "atlas/storage/records.h"

namespace atlas::server {

struct PoseGraphParams {
  // An edge disagreeing with the optimised poses by more than either bound is suspect.
  double suspect_rotation_deg = 2.0;  // degrees
  // Metres at the to-submap's box centre: the larger of this and the voxel count below.
  double suspect_translation_m = 0.25;
  double suspect_translation_voxels = 4.0;    // voxels of the coarser of the edge's two maps
  int max_suspects = 32;                      // edges left out per component and run, at most
  int max_iterations = 100;                   // Levenberg-Marquardt iterations per solve
  double robust_scale = 3.0;                  // Cauchy scale, in floored standard deviations
  double min_rotation_sigma_deg = 0.1;        // no edge is trusted more than this, degrees
  double min_translation_sigma_m = 0.01;      // no edge is trusted more than this, metres,
  double min_translation_sigma_voxels = 0.5;  // nor than this many voxels of its coarser map
};

// The optimisation of one component.
struct ComponentPoses {
  std::vector<storage::OptimisedPose> poses;   // every member, in the component's frame
  std::vector<storage::SuspectEdge> suspects;  // left out, with their residuals
  int edges_used = 0;                          // edges in the final solve
  int solves = 0;                              // 1 + one per suspect found
  double initial_rms = 0.0;                    // whitened residual RMS at the spanning-tree poses
  double final_rms = 0.0;                      // ... and at the optimised ones (suspects left out)
  double seconds = 0.0;
};

// Optimises `component` of `model` starting from the model's poses. Usable edges between two
// members take part, including edges an earlier run found suspect (they are judged again).
// `stop` (optional) is asked between iterations: when it returns true the solve ends early and
// CANCELLED is returned.
absl::StatusOr<ComponentPoses> OptimiseComponent(const GraphModel& model,
                                                 const GraphModel::ComponentInfo& component,
                                                 const PoseGraphParams& params,
                                                 const std::function<bool()>& stop = {});

}  // namespace atlas::server
