// Pose-graph optimisation time against atlas size: synthetic grids of 10, 100 and 1000 submaps
// (8-neighbour edges with small errors, one wrong edge per 100 submaps), and the atlas cut from
// the real fr_078_tidyup map (4 x 3 tiles, as in test_pose_graph). Counters: edges, suspects
// found, wrong edges among them, and the worst pose error before (spanning tree) and after.
//
//   build/test/bench/pose_graph_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <string>

#include "atlas/server/graph_model.h"
#include "atlas/server/pose_graph_optimizer.h"
#include "e2e_scenario.h"
#include "pose_graph_scenario.h"

namespace atlas::integration {
namespace {

constexpr uint64_t kTilePoseSeed = 20261215;  // as test_pose_graph

void Optimise(benchmark::State& state, const PoseGraphScenario& scenario) {
  const server::GraphModel model = server::BuildGraphModel(scenario.submaps, scenario.edges);
  const server::PoseGraphParams params;
  server::ComponentPoses poses;
  for (auto _ : state) {
    auto result = server::OptimiseComponent(model, model.components.front(), params);
    if (!result.ok()) {
      state.SkipWithError(std::string(result.status().message()).c_str());
      return;
    }
    poses = std::move(*result);
  }
  storage::PoseSet set;
  set.poses = poses.poses;
  set.suspects = poses.suspects;
  const server::GraphModel optimised =
      server::BuildGraphModel(scenario.submaps, scenario.edges, {}, set);
  int wrong_found = 0;
  for (const storage::SuspectEdge& suspect : poses.suspects) {
    wrong_found += std::count(scenario.wrong_edge_ids.begin(), scenario.wrong_edge_ids.end(),
                              suspect.edge_id) > 0;
  }
  state.counters["submaps"] = static_cast<double>(scenario.submaps.size());
  state.counters["edges"] = static_cast<double>(scenario.edges.size());
  state.counters["wrong"] = static_cast<double>(scenario.wrong_edge_ids.size());
  state.counters["suspects"] = static_cast<double>(poses.suspects.size());
  state.counters["wrong_found"] = wrong_found;
  state.counters["solves"] = poses.solves;
  state.counters["tree_max_m"] = ErrorsAgainstTruth(model, scenario).max_translation_m;
  state.counters["opt_max_m"] = ErrorsAgainstTruth(optimised, scenario).max_translation_m;
}

void BM_OptimiseSyntheticGrid(benchmark::State& state) {
  const int submaps = static_cast<int>(state.range(0));
  const int columns = submaps == 10 ? 5 : submaps == 100 ? 10 : 40;
  const int rows = submaps / columns;
  Optimise(state, SyntheticGrid(columns, rows, std::max(1, submaps / 100), EdgeNoise()));
}
BENCHMARK(BM_OptimiseSyntheticGrid)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_OptimiseTidyupTiles(benchmark::State& state) {
  const auto tidyup = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kTilePoseSeed);
  if (tidyup == nullptr) {
    state.SkipWithError("cannot read fr_078_tidyup.bt");
    return;
  }
  const auto tiles = tidyup->Tiles(4, 3, kTilePoseSeed);
  Optimise(state, FromTiles(tiles, {{"tile-5", "tile-6"}}, EdgeNoise()));
}
BENCHMARK(BM_OptimiseTidyupTiles)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace atlas::integration

BENCHMARK_MAIN();
