// atlasctl render --min X,Y,Z --max X,Y,Z [--ref SUBMAP] [--resolution M] [--band ZMIN,ZMAX]
//   [--by-robot] -o OUT.png: a top-down picture of the region, height coloured (or tinted by
//   robot), with each merged submap's outline and id and a legend.
#include <iostream>

#include "absl/strings/str_cat.h"
#include "atlas/client/grid_render.h"
#include "cli_common.h"
#include "region_args.h"

namespace atlas::client {
namespace {

struct RenderOptions {
  RegionArgs region;
  std::string output;
  bool by_robot = false;
  int min_pixels = RenderParams{}.min_long_side_pixels;
};

int RunRender(const GlobalOptions& globals, const RenderOptions& o) {
  constexpr const char* kCmd = "render";
  if (o.min_pixels < 1 || o.min_pixels > 16384) {
    return ReportUsage(kCmd, "--min-pixels must be 1 .. 16384");
  }
  absl::StatusOr<v1::QueryGrid2DRequest> request = GridRequestFromArgs(o.region);
  if (!request.ok()) return ReportUsage(kCmd, std::string(request.status().message()));
  request->set_with_heights(true);
  request->set_with_sources(o.by_robot);
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<GridMap> map = client->QueryGrid2D(*request);
  if (!map.ok()) return ReportError(kCmd, map.status());
  RenderParams params;
  params.by_robot = o.by_robot;
  params.min_long_side_pixels = o.min_pixels;
  const RenderedPicture picture = RenderGridPicture(*map, params);
  absl::StatusOr<std::string> png = EncodePng(picture.image);
  if (!png.ok()) return ReportError(kCmd, png.status());
  if (absl::Status written = WriteFileBytes(o.output, *png); !written.ok()) {
    return ReportError(kCmd, written);
  }
  std::cout << "render: reference " << map->info.reference_submap_id() << ", "
            << map->info.submaps_size() << " submaps of " << picture.robots.size() << " robots; "
            << picture.image.width << " x " << picture.image.height << " px, "
            << picture.layout.cell_pixels << " px per " << map->info.resolution()
            << " m cell, heights " << picture.layout.min_z << " .. " << picture.layout.max_z
            << " m -> " << o.output << std::endl;
  return kExitOk;
}

}  // namespace

void AddRenderCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Top-down picture of a box: heights, submap outlines and ids, legend (PNG)");
  AddRegionArgs(*cmd, options->region);
  cmd->add_option("-o,--output", options->output, "Output picture (.png)")->required();
  cmd->add_flag("--by-robot", options->by_robot, "Tint occupied cells by the robot that saw them");
  cmd->add_option("--min-pixels", options->min_pixels,
                  "The map's long side is at least this many pixels (cells drawn as blocks)");
  cmd->callback(
      [&globals, &outcome, options] { outcome.exit_code = RunRender(globals, *options); });
}

}  // namespace atlas::client
