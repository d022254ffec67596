// End-to-end benchmark (not a test) of the server's main job: submaps cut from a real map, each
// moved by a seeded random rigid pose, uploaded with their poses unknown to an in-process atlasd
// (real gRPC on 127.0.0.1, real SQLite file, the real worker pool and aligner), one at a time,
// each job waited for before the next upload.
//
//   BM_SixSubmapsToOneComponent: the end-to-end test's atlas (fr_078_tidyup, 5 cm, 3 x 2 tiles
//     sharing half with their neighbours, three robots): upload-to-edge time of each submap on
//     the full search, time until the atlas is one component, a region query over the whole
//     area (first and repeated), then the refinement path: a new version of a submap and a
//     further submap with an odometry pose.
//   BM_UploadToEdgeByAtlasSize: 100 tiles of fr_079 (5 cm, 20 x 5, sharing half), each from a
//     robot of its own (so every upload takes the full search): upload-to-edge time when the
//     atlas holds about 10, 50 and 100 submaps (median of the five uploads up to that size).
//
// Latency is measured by the client: from the start of the upload to the moment the job is seen
// done on the WatchJobs stream (its edges committed). Counters are seconds.
//
//   atlas_e2e_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "atlas/server/atlas_server.h"
#include "atlas_backend.h"
#include "atlas_session.h"
#include "bench_atlasd.h"
#include "bench_metrics.h"
#include "bench_octree_io.h"
#include "e2e_scenario.h"
#include "submap_cuts.h"

namespace {

using atlas::alignment::Box;
using atlas::alignment::Transform;
using atlas::bench::SubmapCut;
using atlas::integration::AtlasSession;
using atlas::integration::TidyupScenario;
using Clock = std::chrono::steady_clock;

constexpr auto kJobWait = std::chrono::minutes(10);
constexpr uint64_t kPoseSeed = 20261214;
const Box kBuilding079Area =
    Box::FromCorners(Eigen::Vector3d(-9.5, -9.0, -0.5), Eigen::Vector3d(34.0, 8.0, 3.0));

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::unique_ptr<octomap::OcTree> ReadMap(const std::string& name) {
  auto map = atlas::bench::ReadOctreeFile(std::string(ATLAS_TEST_DATA_DIR) + "/" + name);
  if (!map.ok()) {
    std::fprintf(stderr, "cannot read %s: %s\n", name.c_str(),
                 std::string(map.status().message()).c_str());
    std::abort();
  }
  return std::move(*map);
}

// An in-process atlasd on a fresh database in a temporary folder, removed at the end.
class BenchAtlas {
 public:
  BenchAtlas() {
    dir_ = atlas::integration::MakeTempDir("atlas_e2e_bench");
    atlas::integration::BenchAtlasdParams params;
    params.db = dir_ + "/atlas.db";
    server_ = atlas::integration::StartBenchAtlasd(params);
    session_ = std::make_unique<AtlasSession>(server_->address());
  }
  ~BenchAtlas() {
    session_.reset();
    server_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  struct Outcome {
    double seconds = 0.0;  // upload start to the job seen done
    std::vector<std::string> stages;
    bool done = false;
  };
  Outcome UploadAndWait(const std::string& robot, const SubmapCut& cut,
                        const atlas::v1::PoseHint& hint) {
    const auto start = Clock::now();
    auto job = session_->Upload(robot, cut, hint);
    if (!job.ok()) return Outcome{};
    auto ended = session_->jobs().WaitForEnd({*job}, kJobWait);
    const auto ended_at = session_->jobs().EndedAt(*job);
    Outcome outcome;
    outcome.done = ended.ok() && ended->front().state() == atlas::v1::JOB_STATE_DONE;
    outcome.seconds = Seconds((ended_at ? *ended_at : Clock::now()) - start);
    outcome.stages = session_->jobs().Stages(*job);
    return outcome;
  }

  int Components() {
    auto graph = session_->Graph();
    return graph.ok() ? graph->components_size() : -1;
  }
  AtlasSession& session() { return *session_; }

 private:
  std::string dir_;
  std::unique_ptr<atlas::server::AtlasServer> server_;
  std::unique_ptr<AtlasSession> session_;
};

bool TookFullSearch(const std::vector<std::string>& stages) {
  for (const std::string& stage : stages) {
    if (stage.find("full search") != std::string::npos) return true;
  }
  return false;
}

double Median(const std::vector<double>& values) { return atlas::bench::Percentile(values, 50); }

void BM_SixSubmapsToOneComponent(benchmark::State& state) {
  const auto scenario = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
  if (scenario == nullptr) std::abort();
  const std::vector<SubmapCut> tiles = scenario->Six();
  for (auto _ : state) {
    BenchAtlas atlas;
    std::vector<double> full_search;
    const auto start = Clock::now();
    for (size_t i = 0; i < tiles.size(); ++i) {
      const auto outcome = atlas.UploadAndWait(TidyupScenario::RobotOf(i), tiles[i],
                                               atlas::integration::UnknownPoseHint());
      if (!outcome.done) state.SkipWithError(("job failed for " + tiles[i].id).c_str());
      if (TookFullSearch(outcome.stages)) full_search.push_back(outcome.seconds);
    }
    const double all_uploaded = Seconds(Clock::now() - start);
    const Box box = atlas::alignment::TransformBox(tiles.front().T_map_submap.inverse(),
                                                   atlas::integration::TidyupArea());
    std::vector<double> region;
    for (int i = 0; i < 5; ++i) {
      const auto query_start = Clock::now();
      if (!atlas.session().QueryRegion(box, tiles.front().id).ok()) {
        state.SkipWithError("region query failed");
      }
      region.push_back(Seconds(Clock::now() - query_start));
    }
    // The refinement path: the last robot's new version and a further submap, odometry posed.
    std::vector<BenchAtlas::Outcome> refined;
    for (const SubmapCut& cut : {scenario->NewVersionOfLast(), scenario->Further()}) {
      refined.push_back(atlas.UploadAndWait(
          TidyupScenario::RobotOf(tiles.size() - 1), cut,
          atlas::integration::OdometryPoseHint(scenario->T_odom_map() * cut.T_map_submap)));
    }

    state.counters["full_search_n"] = static_cast<double>(full_search.size());
    state.counters["full_search_p50_s"] = Median(full_search);
    state.counters["full_search_max_s"] = atlas::bench::Percentile(full_search, 100);
    state.counters["one_component_s"] = atlas.Components() == 1 ? all_uploaded : -1.0;
    state.counters["region_first_s"] = region.front();
    state.counters["region_p50_s"] = Median(region);
    state.counters["new_version_s"] = refined[0].seconds;
    state.counters["odometry_submap_s"] = refined[1].seconds;
    bool refine_path = true;
    for (const auto& outcome : refined)
      refine_path &= outcome.done && !TookFullSearch(outcome.stages);
    state.counters["refine_path_ok"] = refine_path;
  }
}

void BM_UploadToEdgeByAtlasSize(benchmark::State& state) {
  const std::unique_ptr<octomap::OcTree> map = ReadMap("fr_079.bt");
  atlas::bench::TileLayout layout;
  layout.area = kBuilding079Area;
  layout.columns = 20;
  layout.rows = 5;
  layout.overlap = 0.5;
  const std::vector<SubmapCut> tiles = atlas::bench::CutSubmaps(
      *map, atlas::bench::TileBoxes(layout), "t", atlas::bench::RandomPoseParams(), kPoseSeed);
  for (auto _ : state) {
    BenchAtlas atlas;
    std::vector<double> seconds;
    int failed = 0;
    for (const SubmapCut& tile : tiles) {
      const auto outcome =
          atlas.UploadAndWait("robot-" + tile.id, tile, atlas::integration::UnknownPoseHint());
      failed += !outcome.done;
      seconds.push_back(outcome.seconds);
    }
    for (size_t size : {size_t{10}, size_t{50}, size_t{100}}) {
      const std::vector<double> last_five(seconds.begin() + (size - 5), seconds.begin() + size);
      state.counters["at_" + std::to_string(size) + "_p50_s"] = Median(last_five);
    }
    state.counters["failed_jobs"] = failed;
    state.counters["components"] = atlas.Components();
    state.counters["total_s"] = [&] {
      double total = 0;
      for (double s : seconds) total += s;
      return total;
    }();
  }
}

BENCHMARK(BM_SixSubmapsToOneComponent)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_UploadToEdgeByAtlasSize)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
