#include "pose_graph_scenario.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "atlas/alignment/octree_codec.h"
#include "atlas/server/conversions.h"
#include "atlas/server/edge_information.h"
#include "atlas/server/edge_quality.h"
#include "bench_rng.h"
#include "map_agreement.h"

namespace atlas::integration {
namespace {

using alignment::Transform;

constexpr double kDegree = M_PI / 180.0;
constexpr double kGoodScore = 1.6;    // verification score of the edges with small errors
constexpr double kWrongScore = 1.95;  // ... of the wrong ones: better, so the tree takes them

Transform SmallError(const EdgeNoise& noise, bench::Rng& rng) {
  const Eigen::Vector3d w = Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian()) *
                            noise.rotation_deg * kDegree;
  Transform error = Transform::Identity();
  if (w.norm() > 0) error.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  error.translation() =
      Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian()) * noise.translation_m;
  return error;
}

Transform WrongError(const EdgeNoise& noise, const Eigen::Vector3d& centre_to) {
  Transform error = Transform::Identity();
  error.translate(centre_to + Eigen::Vector3d(noise.wrong_shift_m, 0, 0));
  error.rotate(Eigen::AngleAxisd(noise.wrong_yaw_deg * kDegree, Eigen::Vector3d::UnitZ()));
  error.translate(-centre_to);
  return error;
}

// Appends the edge from -> to with its error.
void AddEdge(PoseGraphScenario& scenario, size_t from, size_t to, bool wrong,
             const EdgeNoise& noise, bench::Rng& rng) {
  const Transform T_from_to = scenario.T_world_submap[from].inverse() * scenario.T_world_submap[to];
  const Transform error =
      wrong ? WrongError(noise, scenario.centre_submap[to]) : SmallError(noise, rng);
  storage::EdgeRecord edge;
  edge.edge_id = static_cast<int64_t>(scenario.edges.size()) + 1;
  edge.from_submap_id = scenario.submaps[from].submap_id;
  edge.from_version = 1;
  edge.to_submap_id = scenario.submaps[to].submap_id;
  edge.to_version = 1;
  edge.T_from_to = (T_from_to * error).matrix();
  edge.method = "default";
  const double score = wrong ? kWrongScore : kGoodScore;
  edge.scores[server::kVerificationScoreKey] = score;
  edge.information = server::HeuristicInformation("default", score);
  if (wrong) scenario.wrong_edge_ids.push_back(edge.edge_id);
  scenario.edges.push_back(std::move(edge));
}

// Three robots take turns.
storage::SubmapRecord Record(const std::string& id, size_t index, double resolution,
                             const storage::AxisBox& box) {
  storage::SubmapRecord submap;
  submap.submap_id = id;
  submap.robot_id = "robot-" + std::to_string(index % 3);
  submap.version = 1;
  submap.resolution = resolution;
  submap.bounding_box = box;
  return submap;
}

bool SharesArea(const alignment::Box& a, const alignment::Box& b) {
  const Eigen::Vector3d shared = a.max.cwiseMin(b.max) - a.min.cwiseMax(b.min);
  const Eigen::Vector3d size = a.Size();
  return shared.x() > 0.2 * size.x() && shared.y() > 0.2 * size.y();
}

}  // namespace

PoseGraphScenario SyntheticGrid(int columns, int rows, int wrong, const EdgeNoise& noise) {
  PoseGraphScenario scenario;
  bench::Rng rng(noise.seed);
  storage::AxisBox box;
  box.min = Eigen::Vector3d(-2, -2, 0);
  box.max = Eigen::Vector3d(2, 2, 2);
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      Transform T = Transform::Identity();
      T.translate(Eigen::Vector3d(3.0 * column, 3.0 * row, 0));
      T.rotate(Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Eigen::Vector3d::UnitZ()));
      scenario.submaps.push_back(Record("g" + std::to_string(scenario.submaps.size()),
                                        scenario.submaps.size(), 0.05, box));
      scenario.T_world_submap.push_back(T);
      scenario.centre_submap.push_back(Eigen::Vector3d(0, 0, 1));
    }
  }
  std::vector<std::pair<size_t, size_t>> pairs;
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      for (const auto& [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {-1, 1}}) {
        if (column + dx < 0 || column + dx >= columns || row + dy >= rows) continue;
        pairs.emplace_back(row * columns + column, (row + dy) * columns + column + dx);
      }
    }
  }
  const size_t wrong_every = wrong > 0 ? std::max<size_t>(1, pairs.size() / wrong) : 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const bool is_wrong = wrong_every > 0 && i % wrong_every == wrong_every / 2 &&
                          static_cast<int>(scenario.wrong_edge_ids.size()) < wrong;
    AddEdge(scenario, pairs[i].first, pairs[i].second, is_wrong, noise, rng);
  }
  return scenario;
}

PoseGraphScenario FromTiles(const std::vector<bench::SubmapCut>& tiles,
                            const std::vector<std::pair<std::string, std::string>>& wrong,
                            const EdgeNoise& noise) {
  PoseGraphScenario scenario;
  bench::Rng rng(noise.seed);
  for (const bench::SubmapCut& tile : tiles) {
    const alignment::OctreeSummary summary = alignment::Summarize(*tile.tree);
    scenario.submaps.push_back(Record(tile.id, scenario.submaps.size(), summary.resolution,
                                      server::AxisBoxFromBox(summary.known_bounds)));
    scenario.submaps.back().node_count = summary.node_count;
    scenario.T_world_submap.push_back(tile.T_map_submap);
    scenario.centre_submap.push_back(tile.centroid_submap);
  }
  for (size_t i = 0; i < tiles.size(); ++i) {
    for (size_t j = i + 1; j < tiles.size(); ++j) {
      if (!SharesArea(tiles[i].crop_map, tiles[j].crop_map)) continue;
      const bool is_wrong =
          std::find(wrong.begin(), wrong.end(), std::pair{tiles[i].id, tiles[j].id}) != wrong.end();
      AddEdge(scenario, i, j, is_wrong, noise, rng);
    }
  }
  return scenario;
}

PoseErrors ErrorsAgainstTruth(const server::GraphModel& model, const PoseGraphScenario& scenario) {
  PoseErrors errors;
  const Transform T_c_0 = model.FindNode(scenario.submaps[0].submap_id)->T_component_submap;
  double sum = 0.0;
  for (size_t i = 0; i < scenario.submaps.size(); ++i) {
    const Transform estimate =
        T_c_0.inverse() * model.FindNode(scenario.submaps[i].submap_id)->T_component_submap;
    const Transform truth = scenario.T_world_submap[0].inverse() * scenario.T_world_submap[i];
    const bench::PlacementError e =
        bench::PlacementErrorAt(estimate, truth, scenario.centre_submap[i]);
    errors.max_rotation_deg = std::max(errors.max_rotation_deg, e.rotation_deg);
    errors.max_translation_m = std::max(errors.max_translation_m, e.translation_m);
    sum += e.translation_m * e.translation_m;
  }
  errors.rms_translation_m = std::sqrt(sum / static_cast<double>(scenario.submaps.size()));
  return errors;
}

}  // namespace atlas::integration
