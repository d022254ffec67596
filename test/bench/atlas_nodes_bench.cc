// Benchmark (not a test) of several atlasd nodes on one atlas: the six tiles of the end-to-end
// scenario (fr_078_tidyup, 5 cm, 3 x 2 tiles sharing half with their neighbours, poses unknown)
// uploaded back to back, spread round-robin over N in-process atlasd nodes (real gRPC on
// 127.0.0.1, one worker and one alignment thread each) or all sent to the first (the others
// then take the jobs waiting in its queue), on one fresh atlas, SQLite (one node only) or
// PostgreSQL (the benchmark's own throw-away server, test/pg).
//
// Counters:
//   aligned_uploads_per_s  uploads whose full search validated at least one edge, divided by
//                          the seconds from the first upload to the last job seen done;
//   aligned_uploads, pairs  those uploads, and the candidate pairs all jobs aligned;
//   seconds                 first upload to last job done;
//   ack_ms_median, ack_ms_max  upload acknowledgement latency (the Upload call), ms.
//
//   nice -n 19 atlas_nodes_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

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
#include "e2e_scenario.h"
#include "submap_cuts.h"

namespace {

using atlas::bench::SubmapCut;
using atlas::integration::AbortBenchmark;
using atlas::integration::AtlasSession;
using atlas::integration::Backend;
using atlas::integration::TidyupScenario;
using Clock = std::chrono::steady_clock;

constexpr auto kJobWait = std::chrono::minutes(20);
constexpr uint64_t kPoseSeed = 20261214;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// "full search: M of N candidate(s) matched ...": M and N, or {0, 0}.
std::pair<int, int> SearchCounts(const std::string& reason) {
  const size_t at = reason.find("full search: ");
  int matched = 0, tried = 0;
  if (at == std::string::npos ||
      std::sscanf(reason.c_str() + at, "full search: %d of %d", &matched, &tried) != 2) {
    return {0, 0};
  }
  return {matched, tried};
}

void BM_AlignedUploads(benchmark::State& state) {
  const Backend backend = state.range(0) != 0 ? Backend::kPostgres : Backend::kSqlite;
  const auto node_count = static_cast<size_t>(state.range(1));
  const bool spread = state.range(2) != 0;
  const auto scenario = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
  if (scenario == nullptr) std::abort();
  const std::vector<SubmapCut> tiles = scenario->Six();
  for (auto _ : state) {
    const std::string dir = atlas::integration::MakeTempDir("atlas_nodes_bench");
    auto db = atlas::integration::FreshAtlas(backend, dir, "atlas");
    if (!db.ok()) AbortBenchmark("a fresh atlas", db.status());
    atlas::integration::BenchAtlasdParams node;  // one worker of one thread per node
    node.db = *db;
    node.workers = 1;
    node.threads_per_alignment = 1;
    std::vector<std::unique_ptr<atlas::server::AtlasServer>> nodes;
    std::vector<std::unique_ptr<AtlasSession>> sessions;
    for (size_t i = 0; i < node_count; ++i) {
      nodes.push_back(atlas::integration::StartBenchAtlasd(node));
      sessions.push_back(std::make_unique<AtlasSession>(nodes.back()->address()));
    }
    std::vector<uint64_t> jobs;
    std::vector<double> ack_ms;
    const auto start = Clock::now();
    for (size_t i = 0; i < tiles.size(); ++i) {
      const auto sent = Clock::now();
      auto job = sessions[spread ? i % node_count : 0]->Upload(
          TidyupScenario::RobotOf(i), tiles[i], atlas::integration::UnknownPoseHint());
      if (!job.ok()) AbortBenchmark("upload " + tiles[i].id, job.status());
      ack_ms.push_back(1000.0 * Seconds(Clock::now() - sent));
      jobs.push_back(*job);
    }
    auto ended = sessions[0]->jobs().WaitForEnd(jobs, kJobWait);
    if (!ended.ok()) AbortBenchmark("wait for the jobs", ended.status());
    const double seconds = Seconds(Clock::now() - start);
    int aligned = 0, pairs = 0;
    for (const atlas::v1::Job& job : *ended) {
      const auto [matched, tried] = SearchCounts(job.reason());
      aligned += matched > 0 ? 1 : 0;
      pairs += tried;
    }
    state.counters["aligned_uploads_per_s"] = aligned / seconds;
    state.counters["aligned_uploads"] = aligned;
    state.counters["pairs"] = pairs;
    state.counters["seconds"] = seconds;
    state.counters["ack_ms_median"] = atlas::bench::Percentile(ack_ms, 50);
    state.counters["ack_ms_max"] = atlas::bench::Percentile(ack_ms, 100);
    sessions.clear();
    nodes.clear();
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
}
// {0 = SQLite, 1 = PostgreSQL} x nodes x {0 = every upload to the first node, 1 = round-robin}.
BENCHMARK(BM_AlignedUploads)
    ->ArgNames({"postgres", "nodes", "spread"})
    ->Args({0, 1, 1})
    ->Args({1, 1, 1})
    ->Args({1, 2, 1})
    ->Args({1, 3, 1})
    ->Args({1, 3, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
