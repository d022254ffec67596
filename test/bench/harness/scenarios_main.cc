// atlas_bench_scenarios: generates a benchmark suite's scenario pairs from real maps.
//
//   atlas_bench_scenarios --suite S.json --out DIR [--filter REGEX] [--data-dir DIR] [--dry-run]
//       writes DIR/<scenario>/{scene.bt, model.bt, scene.ply, model.ply, truth.json}
//       (--dry-run: only prints each pair's clean and box overlaps, fast, to pick boxes)
//   atlas_bench_scenarios --info MAP [--cell M]
//       prints a map's resolution, bounds and a top view of its occupied voxels
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "bench_cli.h"
#include "bench_octree_io.h"
#include "scenario.h"

namespace {

namespace fs = std::filesystem;
using atlas::bench::ScenarioSpec;

int Info(const std::string& path, double cell) {
  auto tree_or = atlas::bench::ReadOctreeFile(path);
  if (!tree_or.ok()) {
    std::cerr << tree_or.status() << "\n";
    return 1;
  }
  const octomap::OcTree& tree = **tree_or;
  const auto occupied = atlas::bench::OccupiedVoxelCentres(tree);
  double kx0, ky0, kz0, kx1, ky1, kz1;
  tree.getMetricMin(kx0, ky0, kz0);
  tree.getMetricMax(kx1, ky1, kz1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& p : occupied) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::printf("%s\n  resolution %.3f m, %zu nodes, %zu leaves, %zu occupied voxels\n", path.c_str(),
              tree.getResolution(), tree.size(), tree.getNumLeafNodes(), occupied.size());
  std::printf("  known bounds    (%.2f, %.2f, %.2f) - (%.2f, %.2f, %.2f)\n", kx0, ky0, kz0, kx1,
              ky1, kz1);
  if (occupied.empty()) return 0;
  std::printf("  occupied bounds (%.2f, %.2f, %.2f) - (%.2f, %.2f, %.2f)\n", lo.x(), lo.y(), lo.z(),
              hi.x(), hi.y(), hi.z());
  if (cell <= 0.0) cell = std::max({1.0, (hi.x() - lo.x()) / 100.0, (hi.y() - lo.y()) / 60.0});
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 1;
  std::vector<int> counts(static_cast<size_t>(nx * ny), 0);
  std::vector<int> z_hist(static_cast<size_t>(std::ceil(hi.z() - lo.z())) + 1, 0);
  for (const auto& p : occupied) {
    const int ix = static_cast<int>((p.x() - lo.x()) / cell);
    const int iy = static_cast<int>((p.y() - lo.y()) / cell);
    ++counts[static_cast<size_t>(iy * nx + ix)];
    ++z_hist[static_cast<size_t>(p.z() - lo.z())];
  }
  const int peak = *std::max_element(counts.begin(), counts.end());
  std::printf("  top view, cell %.2f m, x right from %.1f, y up from %.1f (' .:+#' = density)\n",
              cell, lo.x(), lo.y());
  const char* shades = " .:+#";
  for (int iy = ny - 1; iy >= 0; --iy) {
    std::printf("  %7.1f |", lo.y() + iy * cell);
    for (int ix = 0; ix < nx; ++ix) {
      const int c = counts[static_cast<size_t>(iy * nx + ix)];
      const int shade = c == 0 ? 0 : 1 + std::min(3, static_cast<int>(4.0 * c / (peak + 1)));
      std::putchar(shades[shade]);
    }
    std::putchar('\n');
  }
  std::printf("  x axis ticks every 10 cells (%.1f m)\n  occupied voxels per metre of height:",
              10 * cell);
  for (size_t i = 0; i < z_hist.size(); ++i) std::printf(" [%.0f]%d", lo.z() + i, z_hist[i]);
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string suite_path, out_dir, filter = ".*", data_dir_override, info_map;
  double cell = 0.0;
  bool dry_run = false;
  CLI::App app("Cuts scenario pairs out of real maps and writes them with their truth.",
               "atlas_bench_scenarios");
  app.add_option("--suite", suite_path, "suite JSON file")->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "output directory (one folder per scenario)");
  app.add_option("--filter", filter, "regex on scenario names")->check(atlas::bench::RegexCheck());
  app.add_option("--data-dir", data_dir_override, "map directory instead of the suite's");
  app.add_flag("--dry-run", dry_run, "print the overlaps only, write nothing");
  app.add_option("--info", info_map, "print a map's bounds and a top view, then exit");
  app.add_option("--cell", cell, "cell of the --info top view, metres")
      ->check(CLI::NonNegativeNumber);
  if (const int rc = atlas::bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (!info_map.empty()) return Info(info_map, cell);
  if (suite_path.empty() || (out_dir.empty() && !dry_run)) {
    std::cerr << "atlas_bench_scenarios: --suite and --out (or --dry-run) are required\n"
              << app.help();
    return 2;
  }
  auto suite = atlas::bench::LoadSuite(suite_path);
  if (!suite.ok()) {
    std::cerr << suite.status() << "\n";
    return 1;
  }
  const std::string data_dir = data_dir_override.empty() ? suite->data_dir : data_dir_override;
  const std::regex pattern(filter);
  int failures = 0, written = 0;
  std::printf("%-34s %6s %6s %6s %6s %8s %8s %6s\n", "scenario", "res", "r", "r_clean", "r_box",
              "v_scene", "v_model", "sec");
  for (const ScenarioSpec& spec : suite->scenarios) {
    if (!std::regex_search(spec.name, pattern)) continue;
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json truth;
    const std::string dir = dry_run ? std::string() : (fs::path(out_dir) / spec.name).string();
    const absl::Status status =
        atlas::bench::GenerateScenario(spec, suite->name, data_dir, dir, dry_run, &truth);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!status.ok()) {
      std::fprintf(stderr, "%s: %s\n", spec.name.c_str(), status.ToString().c_str());
      ++failures;
      continue;
    }
    ++written;
    auto number = [&](const char* key) {
      return truth.contains(key) ? truth[key].get<double>() : -1.0;
    };
    const nlohmann::json counts = truth.contains("overlap_counts") ? truth["overlap_counts"]
                                  : truth.contains("clean_counts") ? truth["clean_counts"]
                                                                   : nlohmann::json::object();
    std::printf("%-34s %6.3f %6.3f %6.3f %6.3f %8zu %8zu %6.1f%s\n", spec.name.c_str(),
                number("resolution"), number("overlap"), number("overlap_clean"),
                number("overlap_known_boxes"), counts.value("v_scene", size_t{0}),
                counts.value("v_model", size_t{0}), seconds,
                spec.overlapping ? "" : "  (no match)");
    std::fflush(stdout);
  }
  std::printf("%d scenarios %s, %d failed\n", written, dry_run ? "checked" : "written", failures);
  return failures == 0 ? 0 : 1;
}
