// atlasctl grid --min X,Y,Z --max X,Y,Z [--ref SUBMAP] [--resolution M] [--band ZMIN,ZMAX]
//   -o OUT.pgm [--png]: the region's 2D occupancy grid as OUT.pgm + OUT.yaml (ROS map_server),
//   and OUT.png with --png.
#include <filesystem>
#include <iostream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "atlas/client/map_server_files.h"
#include "cli_common.h"
#include "region_args.h"

namespace atlas::client {
namespace {

struct GridOptions {
  RegionArgs region;
  std::string output;
  bool png = false;
};

// OUT.pgm -> OUT.yaml / OUT.png.
std::string Sibling(const std::string& pgm_path, const std::string& extension) {
  return pgm_path.substr(0, pgm_path.size() - 4) + extension;
}

absl::Status WriteGridFiles(const GridMap& map, const GridOptions& o) {
  const std::string yaml_path = Sibling(o.output, ".yaml");
  if (absl::Status pgm = WriteFileBytes(o.output, EncodePgm(map)); !pgm.ok()) return pgm;
  const std::string image = std::filesystem::path(o.output).filename().string();
  if (absl::Status yaml = WriteFileBytes(yaml_path, MapServerYaml(map, image)); !yaml.ok()) {
    return yaml;
  }
  if (!o.png) return absl::OkStatus();
  absl::StatusOr<std::string> png = EncodePng(GridImage(map));
  if (!png.ok()) return png.status();
  return WriteFileBytes(Sibling(o.output, ".png"), *png);
}

int RunGrid(const GlobalOptions& globals, const GridOptions& o) {
  constexpr const char* kCmd = "grid";
  if (!absl::EndsWith(o.output, ".pgm") || o.output.size() <= 4) {
    return ReportUsage(kCmd, absl::StrCat("-o must name a .pgm file, not '", o.output, "'"));
  }
  absl::StatusOr<v1::QueryGrid2DRequest> request = GridRequestFromArgs(o.region);
  if (!request.ok()) return ReportUsage(kCmd, std::string(request.status().message()));
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<GridMap> map = client->QueryGrid2D(*request);
  if (!map.ok()) return ReportError(kCmd, map.status());
  if (absl::Status written = WriteGridFiles(*map, o); !written.ok()) {
    return ReportError(kCmd, written);
  }
  const v1::GridInfo& info = map->info;
  std::cout << "grid: reference " << info.reference_submap_id() << ", " << info.submaps_size()
            << " submaps merged; " << info.width() << " x " << info.height() << " cells at "
            << info.resolution() << " m, band " << info.band_min_z() << " .. " << info.band_max_z()
            << " m; occupied " << info.occupied_cells() << ", free " << info.free_cells()
            << ", unknown " << info.unknown_cells() << " -> " << o.output << ", "
            << Sibling(o.output, ".yaml") << (o.png ? ", " + Sibling(o.output, ".png") : "")
            << std::endl;
  return kExitOk;
}

}  // namespace

void AddGridCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<GridOptions>();
  CLI::App* cmd = app.add_subcommand(
      "grid", "2D occupancy grid of a box (ROS map_server PGM + YAML, optional PNG)");
  AddRegionArgs(*cmd, options->region);
  cmd->add_option("-o,--output", options->output, "Output OUT.pgm (OUT.yaml beside it)")
      ->required();
  cmd->add_flag("--png", options->png, "Also write OUT.png");
  cmd->callback([&globals, &outcome, options] { outcome.exit_code = RunGrid(globals, *options); });
}

}  // namespace atlas::client
