// Occupancy verification benchmark (not a test): one Verify() of a map against itself, moved by
// a small rigid motion, with the occupied sample in random order and in Morton-curve order (the
// order MakeVerifyData gives it). Same counts either way; the curve order reads the dense grid
// in runs instead of at random. fr_079.bt (5 cm indoor) and fr_campus.bt (20 cm outdoor).
//
//   verify_order_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "atlas/alignment/verify_params.h"
#include "map_cloud.h"
#include "occupancy_verifier.h"

namespace {

using atlas::alignment::OccupancyVerifier;
using atlas::alignment::VerifyData;
using atlas::alignment::VerifyParams;

struct BenchMap {
  std::unique_ptr<octomap::OcTree> tree;
  VerifyData curve_order;  // as the pipeline prepares it
  std::vector<Eigen::Vector3f> random_order;
};

const BenchMap& Load(const std::string& name) {
  static std::map<std::string, BenchMap> maps;
  auto [it, inserted] = maps.try_emplace(name);
  if (!inserted) return it->second;
  BenchMap& map = it->second;
  map.tree = std::make_unique<octomap::OcTree>(0.1);
  if (!map.tree->readBinary(std::string(ATLAS_TEST_DATA_DIR) + "/" + name)) {
    std::fprintf(stderr, "verify_order_bench: cannot read %s\n", name.c_str());
    std::abort();
  }
  const std::vector<Eigen::Vector3f> occupied = atlas::alignment::OccupiedVoxelCentres(*map.tree);
  map.curve_order = atlas::alignment::MakeVerifyData(*map.tree, occupied, VerifyParams{});
  map.random_order = map.curve_order.sample;
  std::shuffle(map.random_order.begin(), map.random_order.end(), std::mt19937(7));
  return map;
}

void BM_Verify(benchmark::State& state, const std::string& name, bool curve_order) {
  const BenchMap& map = Load(name);
  atlas::alignment::VerifyMap view = map.curve_order.view();
  if (!curve_order) view.occupied_sample = &map.random_order;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.3, -0.2, 0.05);
  const OccupancyVerifier verifier(VerifyParams{});
  double score = 0;
  for (auto _ : state) {
    score = verifier.Verify(view, view, T).score;
    benchmark::DoNotOptimize(score);
  }
  state.counters["score"] = score;
  state.counters["grid_mb"] = static_cast<double>(view.grid->size()) / 1e6;
  state.counters["cell_cm"] = view.grid->cell() * 100;
  state.counters["lookups"] = 2.0 * static_cast<double>(view.occupied_sample->size());
}

BENCHMARK_CAPTURE(BM_Verify, fr079_random, std::string("fr_079.bt"), false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Verify, fr079_curve, std::string("fr_079.bt"), true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Verify, campus_random, std::string("fr_campus.bt"), false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Verify, campus_curve, std::string("fr_campus.bt"), true)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
