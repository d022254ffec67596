// atlasctl region --min X,Y,Z --max X,Y,Z [--ref SUBMAP] [--resolution R] -o OUT.bt|OUT.ot
//   [--png TOP.png]
#include <cmath>
#include <iostream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/client/png_writer.h"
#include "atlas/client/top_down_image.h"
#include "cli_common.h"
#include "region_args.h"

namespace atlas::client {
namespace {

struct RegionOptions {
  RegionArgs region;
  std::string output;
  std::string png;
  double png_pixel = 0.0;
};

int RunRegion(const GlobalOptions& globals, const RegionOptions& o) {
  constexpr const char* kCmd = "region";
  absl::StatusOr<alignment::Box> box = BoxFromArgs(o.region);
  if (!box.ok()) return ReportUsage(kCmd, std::string(box.status().message()));
  if (!std::isfinite(o.region.resolution) || o.region.resolution < 0) {
    return ReportUsage(kCmd, "--resolution must be >= 0 (0 = finest of the merged submaps)");
  }
  if (o.output.empty() && o.png.empty()) {
    return ReportUsage(kCmd, "give -o OUT.bt|OUT.ot and/or --png TOP.png");
  }
  alignment::OctreeFormat format = alignment::OctreeFormat::kBinary;
  if (!o.output.empty()) {
    const std::optional<alignment::OctreeFormat> f = alignment::FormatFromPath(o.output);
    if (!f) {
      return ReportUsage(kCmd, absl::StrCat("cannot tell the format of '", o.output,
                                            "': the file name must end in .bt or .ot"));
    }
    format = *f;
  }

  v1::QueryRegionRequest request;
  *request.mutable_box() = BoxToProto(*box);
  request.set_reference_submap_id(o.region.ref);
  request.set_resolution(o.region.resolution);
  request.set_format(format == alignment::OctreeFormat::kBinary ? v1::OCTREE_FORMAT_BT
                                                                : v1::OCTREE_FORMAT_OT);

  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  std::ostringstream bytes;
  absl::StatusOr<v1::RegionInfo> info = client->QueryRegion(request, bytes);
  if (!info.ok()) return ReportError(kCmd, info.status());
  const std::string data = std::move(bytes).str();
  if (!o.output.empty()) {
    absl::Status written = WriteFileBytes(o.output, data);
    if (!written.ok()) return ReportError(kCmd, written);
  }
  std::cout << "region: reference " << info->reference_submap_id() << ", component "
            << info->component_id() << ", merged " << absl::StrJoin(info->submap_ids(), ",")
            << "; resolution " << info->resolution() << " m, " << info->node_count() << " nodes, "
            << data.size() << " bytes";
  if (!o.output.empty()) std::cout << " -> " << o.output;
  std::cout << std::endl;

  if (!o.png.empty()) {
    absl::StatusOr<std::unique_ptr<octomap::OcTree>> tree = alignment::DecodeOctree(data, format);
    if (!tree.ok()) return ReportError(kCmd, tree.status());
    TopDownParams params;
    params.bounds = &*box;
    params.pixel_size = o.png_pixel;
    const TopDownImage image = RenderTopDown(**tree, params);
    absl::StatusOr<std::string> png = EncodePng(image.image);
    if (!png.ok()) return ReportError(kCmd, png.status());
    absl::Status written = WriteFileBytes(o.png, *png);
    if (!written.ok()) return ReportError(kCmd, written);
    std::cout << "top-down: " << image.image.width << " x " << image.image.height << " px at "
              << image.pixel_size << " m/px, heights " << image.min_z << " .. " << image.max_z
              << " m -> " << o.png << std::endl;
  }
  return kExitOk;
}

}  // namespace

void AddRegionCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<RegionOptions>();
  CLI::App* cmd = app.add_subcommand(
      "region", "Merged map of an axis-aligned box (in the reference submap's frame)");
  AddRegionArgs(*cmd, options->region, /*with_band=*/false);
  cmd->add_option("-o,--output", options->output, "Output OctoMap (.bt or .ot)");
  cmd->add_option("--png", options->png, "Also write a top-down picture of the merged map");
  cmd->add_option("--png-pixel", options->png_pixel, "Metres per pixel of --png (0 = resolution)");
  cmd->callback(
      [&globals, &outcome, options] { outcome.exit_code = RunRegion(globals, *options); });
}

}  // namespace atlas::client
