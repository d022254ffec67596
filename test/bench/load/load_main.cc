// atlas_load: N robots uploading real submaps, M region queriers and W job watchers against a
// real atlasd started on 127.0.0.1:0 with a temporary database, for a bounded time (robots also
// by count). Prints one Markdown row: rates, latency percentiles, refusals, errors and atlasd's
// peak RSS (VmHWM). --header prints the table's header first.
#include <signal.h>
#include <stdlib.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/alignment/region_builder.h"
#include "atlas/client/atlas_client.h"
#include "atlasd_process.h"
#include "bench_cli.h"
#include "bench_metrics.h"
#include "load_clients.h"

namespace atlas::bench {
namespace {

struct Options {
  int robots = 1;
  int queriers = 4;
  int watchers = 64;
  double seconds = 30.0;
  int max_uploads = 40;
  int workers = 2;
  std::string atlasd = ATLASD_PATH;
  std::string data = ATLAS_TEST_DATA_DIR;
  std::string db;  // atlasd's --db; empty = a SQLite file in a fresh temporary directory
  bool header = false;
};

// Windows of `window` metres (full height) stepped along x and y over a real map: submaps a
// robot could have mapped, each in the map's frame.
std::vector<std::string> CutSubmaps(const std::string& path, double window, size_t max_count) {
  auto tree =
      alignment::DecodeOctree(integration::ReadWholeFile(path), alignment::OctreeFormat::kBinary);
  if (!tree.ok()) return {};
  const alignment::Box bounds = alignment::Summarize(**tree).known_bounds;
  std::vector<alignment::RegionPart> parts(1);
  parts[0].name = path;
  parts[0].tree = tree->get();
  std::vector<std::string> submaps;
  for (double x = bounds.min.x(); x < bounds.max.x() && submaps.size() < max_count; x += window) {
    for (double y = bounds.min.y(); y < bounds.max.y() && submaps.size() < max_count; y += window) {
      const alignment::Box box = alignment::Box::FromCorners(
          {x, y, bounds.min.z()}, {x + window, y + window, bounds.max.z()});
      auto region = alignment::BuildRegion(parts, box);
      if (!region.ok() || region->tree->size() < 5000) continue;  // mostly empty window
      submaps.push_back(alignment::EncodeOctree(*region->tree, alignment::OctreeFormat::kBinary));
    }
  }
  return submaps;
}

uint64_t PeakRssKib(pid_t pid) {
  std::ifstream status(absl::StrCat("/proc/", pid, "/status"));
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6));
  }
  return 0;
}

OpStats Merge(std::vector<std::future<OpStats>>& futures) {
  OpStats all;
  for (auto& future : futures) {
    OpStats one = future.get();
    all.latencies_ms.insert(all.latencies_ms.end(), one.latencies_ms.begin(),
                            one.latencies_ms.end());
    all.resource_exhausted += one.resource_exhausted;
    for (const auto& [code, count] : one.errors) all.errors[code] += count;
    all.events += one.events;
  }
  return all;
}

std::string Errors(const std::vector<const OpStats*>& roles) {
  std::map<std::string, int> errors;
  for (const OpStats* role : roles) {
    for (const auto& [code, count] : role->errors) errors[code] += count;
  }
  if (errors.empty()) return "0";
  std::string text;
  for (const auto& [code, count] : errors)
    absl::StrAppend(&text, text.empty() ? "" : ", ", code, " ", count);
  return text;
}

void PrintHeader() {
  std::cout << "| robots | queriers | watchers | uploads | uploads/s | upload p50 / p99 ms | "
               "queries | queries/s | query p50 / p99 ms | job updates seen | "
               "RESOURCE_EXHAUSTED (uploads / queries) | other errors | atlasd peak RSS |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string Latency(const OpStats& stats) {
  return absl::StrFormat("%.0f / %.0f", Percentile(stats.latencies_ms, 50),
                         Percentile(stats.latencies_ms, 99));
}

int Run(const Options& options) {
  std::vector<std::string> submaps = CutSubmaps(options.data + "/fr_079.bt", 6.0, 8);
  for (std::string& submap : CutSubmaps(options.data + "/geb079.bt", 6.0, 4)) {
    submaps.push_back(std::move(submap));
  }
  if (submaps.size() < 2) {
    std::cerr << "atlas_load: could not cut submaps from " << options.data << "\n";
    return 1;
  }
  std::string dir = (std::filesystem::temp_directory_path() / "atlas_load_XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) return 1;
  integration::AtlasdProcess atlasd = integration::SpawnAtlasd(
      options.atlasd,
      {"--db", options.db.empty() ? dir + "/atlas.db" : options.db, "--listen", "127.0.0.1:0",
       "--workers", std::to_string(options.workers), "--log-level", "warn"},
      dir + "/atlasd", std::chrono::seconds(60));
  if (atlasd.address.empty()) {
    std::cerr << "atlas_load: atlasd did not start: "
              << integration::ReadWholeFile(atlasd.stderr_path);
    return 1;
  }

  LoadParams params;
  params.target = atlasd.address;
  params.max_uploads_per_robot = options.max_uploads;
  params.reference_id = "load-base";
  {
    // The reference every query is made in: the first submap, uploaded before the clock starts.
    client::AtlasClientParams client_params;
    client_params.target = atlasd.address;
    client::AtlasClient client(client_params);
    v1::UploadHeader header;
    header.set_robot_id("load-base-robot");
    header.set_submap_id(params.reference_id);
    header.set_format(v1::OCTREE_FORMAT_BT);
    std::istringstream in(submaps[0]);
    auto stored = client.UploadSubmap(header, in);
    if (!stored.ok()) {
      std::cerr << "atlas_load: base upload failed: " << stored.status() << "\n";
      return 1;
    }
    auto tree = alignment::DecodeOctree(submaps[0], alignment::OctreeFormat::kBinary);
    const Eigen::Vector3d centre = alignment::Summarize(**tree).known_bounds.Center();
    params.query_box = alignment::Box::FromCorners(centre - Eigen::Vector3d(2.0, 2.0, 1.0),
                                                   centre + Eigen::Vector3d(2.0, 2.0, 1.0));
  }
  params.submaps = std::move(submaps);

  const auto start = std::chrono::steady_clock::now();
  params.stop = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(options.seconds));
  std::vector<std::future<OpStats>> robots, queriers, watchers;
  for (int i = 0; i < options.watchers; ++i) {
    watchers.push_back(std::async(std::launch::async, RunWatcher, std::cref(params)));
  }
  for (int i = 0; i < options.robots; ++i) {
    robots.push_back(std::async(std::launch::async, RunRobot, std::cref(params), i));
  }
  for (int i = 0; i < options.queriers; ++i) {
    queriers.push_back(std::async(std::launch::async, RunQuerier, std::cref(params)));
  }
  const OpStats uploads = Merge(robots);
  const OpStats queries = Merge(queriers);
  const OpStats watched = Merge(watchers);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const uint64_t peak_kib = PeakRssKib(atlasd.pid);
  integration::StopAtlasd(atlasd, SIGTERM, std::chrono::seconds(30));
  std::filesystem::remove_all(dir);

  if (options.header) PrintHeader();
  std::cout << absl::StrFormat(
      "| %d | %d | %d | %d | %.2f | %s | %d | %.2f | %s | %d | %d / %d | %s | %.0f MiB |\n",
      options.robots, options.queriers, options.watchers, uploads.latencies_ms.size(),
      uploads.latencies_ms.size() / elapsed, Latency(uploads), queries.latencies_ms.size(),
      queries.latencies_ms.size() / elapsed, Latency(queries), watched.events,
      uploads.resource_exhausted, queries.resource_exhausted,
      Errors({&uploads, &queries, &watched}), peak_kib / 1024.0);
  return 0;
}

}  // namespace
}  // namespace atlas::bench

int main(int argc, char** argv) {
  atlas::bench::Options options;
  CLI::App app{"atlas_load: concurrent robots, region queriers and job watchers against atlasd",
               "atlas_load"};
  app.add_option("--robots", options.robots, "uploading robot clients")->check(CLI::Range(0, 1024));
  app.add_option("--queriers", options.queriers, "region query clients")
      ->check(CLI::Range(0, 1024));
  app.add_option("--watchers", options.watchers, "WatchJobs clients")->check(CLI::Range(0, 1024));
  app.add_option("--seconds", options.seconds, "run time, s")->check(CLI::Range(1.0, 600.0));
  app.add_option("--max-uploads", options.max_uploads, "uploads per robot at most")
      ->check(CLI::Range(1, 10000));
  app.add_option("--workers", options.workers, "atlasd worker threads")->check(CLI::Range(1, 64));
  app.add_option("--atlasd", options.atlasd, "atlasd binary");
  app.add_option("--data", options.data, "folder of the real maps (test/data)");
  app.add_option("--db", options.db,
                 "atlasd's database (a postgresql:// URL to measure that backend; default: a "
                 "fresh SQLite file)");
  app.add_flag("--header", options.header, "print the Markdown table header first");
  if (const int code = atlas::bench::ParseCommandLine(app, argc, argv); code >= 0) return code;
  return atlas::bench::Run(options);
}
