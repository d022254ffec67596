// Atlases with known truth for the pose-graph optimisation's test and benchmark: submaps with
// their true poses, and edges between neighbours that carry the true relative pose with a known
// small error, a few of them a deliberately wrong one (a yaw about the to-submap's centre and a
// shift, as a match that slid along a wall gives), with the best verification score so that the
// spanning tree trusts them.
//
// Thread safety: free functions over values; thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "atlas/alignment/frames.h"
#include "atlas/server/graph_model.h"
#include "atlas/storage/records.h"
#include "submap_cuts.h"

namespace atlas::integration {

struct EdgeNoise {
  double rotation_deg = 0.3;    // standard deviation per axis of each edge's error, degrees
  double translation_m = 0.03;  // ... per axis, metres
  double wrong_yaw_deg = 4.0;   // the wrong edges' error
  double wrong_shift_m = 0.6;
  uint64_t seed = 7;
};

struct PoseGraphScenario {
  std::vector<storage::SubmapRecord> submaps;        // version 1 each
  std::vector<storage::EdgeRecord> edges;            // edge ids 1, 2, ... (the insert order)
  std::vector<alignment::Transform> T_world_submap;  // the truth, per submap
  std::vector<Eigen::Vector3d> centre_submap;        // where the errors are measured, per submap
  std::vector<int64_t> wrong_edge_ids;
};

// A columns x rows grid of synthetic submaps 3 m apart (boxes 4 x 4 x 2 m at 5 cm, frames with
// random yaw), an edge to each of the 8 neighbours; `wrong` edges spread evenly are wrong.
PoseGraphScenario SyntheticGrid(int columns, int rows, int wrong, const EdgeNoise& noise);

// The tiles as submaps (boxes and resolutions from their octrees), an edge between every two
// tiles that share at least a fifth of a tile's width and depth; the pairs in `wrong` (from, to
// ids) get the wrong error.
PoseGraphScenario FromTiles(const std::vector<bench::SubmapCut>& tiles,
                            const std::vector<std::pair<std::string, std::string>>& wrong,
                            const EdgeNoise& noise);

struct PoseErrors {
  double max_rotation_deg = 0.0;
  double max_translation_m = 0.0;  // at each submap's centre
  double rms_translation_m = 0.0;
};
// Every submap of the model against the truth, relative to the scenario's first submap.
PoseErrors ErrorsAgainstTruth(const server::GraphModel& model, const PoseGraphScenario& scenario);

}  // namespace atlas::integration
