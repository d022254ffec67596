// 2D grid benchmark (not a test): fr_079.bt (5 cm) uploaded to an in-process atlasd (real
// SQLite file), then the 2D occupancy grid of a 40 x 20 m box around the map's centre at 5 cm
// (800 x 400 cells), over the map's whole height, asked straight of the coordinator: with a cold
// cache (the stored blob read and decoded, its voxels in the box moved, each query), with a
// warm one (the submap decoded and placed by an earlier query), and warm with each cell's top
// height and source submap (what atlasctl render asks for). Reports p50 / p90 in milliseconds.
//
//   grid_query_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "atlas/alignment/box.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/server/atlas_server.h"
#include "atlas/v1/atlas.grpc.pb.h"
#include "bench_metrics.h"
#include "bench_octree_io.h"

namespace {

using atlas::alignment::Box;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "grid_query_bench: %s\n", what.c_str());
  std::abort();
}

// The benchmark's atlas: one 5 cm submap, built once for all benchmarks of this process.
class GridBenchAtlas {
 public:
  GridBenchAtlas() {
    std::string pattern = (std::filesystem::temp_directory_path() / "atlas_bench_XXXXXX").string();
    dir_ = mkdtemp(pattern.data());
    auto bytes = atlas::bench::ReadTextFile(std::string(ATLAS_TEST_DATA_DIR) + "/fr_079.bt");
    if (!bytes.ok()) Fail("cannot read fr_079.bt");
    auto tree = atlas::alignment::DecodeOctree(*bytes, atlas::alignment::OctreeFormat::kBinary);
    if (!tree.ok()) Fail("cannot decode fr_079.bt");
    const Box bounds = atlas::alignment::Summarize(**tree).known_bounds;
    atlas::server::ServerConfig config;
    config.listen = "127.0.0.1:0";
    config.db = dir_ + "/atlas.db";
    auto server = atlas::server::AtlasServer::Start(config, nullptr);
    if (!server.ok()) Fail(std::string(server.status().message()));
    server_ = std::move(*server);
    Upload(*bytes);
    const Eigen::Vector3d centre = bounds.Center();
    box_ = Box::FromCorners(Eigen::Vector3d(centre.x() - 20, centre.y() - 10, bounds.min.z()),
                            Eigen::Vector3d(centre.x() + 20, centre.y() + 10, bounds.max.z()));
  }
  ~GridBenchAtlas() {
    server_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  // Cells of the grid (0 on error), with its occupied count.
  size_t Query(bool render_layers, size_t* occupied) {
    atlas::server::GridQuery query;
    query.box = box_;
    query.resolution = 0.05;
    query.with_heights = render_layers;
    query.with_sources = render_layers;
    auto grid = server_->coordinator().QueryGrid(query);
    if (!grid.ok()) return 0;
    *occupied = grid->grid.occupied_cells;
    return grid->grid.cells.size();
  }

  atlas::server::OctreeCache& cache() { return server_->coordinator().cache(); }
  atlas::server::RegionService& regions() { return server_->coordinator().regions(); }

 private:
  void Upload(const std::string& bytes) {
    auto stub = atlas::v1::AtlasService::NewStub(
        grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    atlas::v1::UploadSubmapResponse response;
    auto writer = stub->UploadSubmap(&context, &response);
    atlas::v1::UploadSubmapRequest message;
    message.mutable_header()->set_robot_id("bench");
    message.mutable_header()->set_submap_id("fr_079");
    message.mutable_header()->set_format(atlas::v1::OCTREE_FORMAT_BT);
    message.mutable_header()->mutable_pose()->mutable_unknown();
    writer->Write(message);
    for (size_t offset = 0; offset < bytes.size(); offset += 1u << 20) {
      message.Clear();
      message.set_chunk(bytes.substr(offset, 1u << 20));
      writer->Write(message);
    }
    writer->WritesDone();
    if (!writer->Finish().ok()) Fail("upload failed");
  }

  std::string dir_;
  std::unique_ptr<atlas::server::AtlasServer> server_;
  Box box_;
};

GridBenchAtlas& Atlas() {
  static GridBenchAtlas atlas;
  return atlas;
}

void RunGrids(benchmark::State& state, bool cold, bool render_layers) {
  GridBenchAtlas& atlas = Atlas();
  size_t cells = 0, occupied = 0;
  if (!cold) {
    atlas.Query(render_layers, &occupied);  // decodes the submap and has it placed
    atlas.regions().WaitForPlacements();
  }
  std::vector<double> ms;
  for (auto _ : state) {
    if (cold) atlas.cache().Clear();
    const auto start = std::chrono::steady_clock::now();
    cells = atlas.Query(render_layers, &occupied);
    const auto stop = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    if (cold) atlas.regions().WaitForPlacements();
    if (cells == 0) state.SkipWithError("grid query failed");
  }
  state.counters["p50_ms"] = atlas::bench::Percentile(ms, 50);
  state.counters["p90_ms"] = atlas::bench::Percentile(ms, 90);
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["occupied"] = static_cast<double>(occupied);
}

void BM_GridCold(benchmark::State& state) { RunGrids(state, true, false); }
void BM_GridWarm(benchmark::State& state) { RunGrids(state, false, false); }
void BM_GridWarmHeightsAndSources(benchmark::State& state) { RunGrids(state, false, true); }

BENCHMARK(BM_GridCold)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_GridWarm)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_GridWarmHeightsAndSources)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);

}  // namespace

BENCHMARK_MAIN();
