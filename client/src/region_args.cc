#include "region_args.h"

#include <cmath>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "atlas/client/matrix_args.h"

namespace atlas::client {
namespace {

void SetVec3(const Eigen::Vector3d& p, v1::Vec3* out) {
  out->set_x(p.x());
  out->set_y(p.y());
  out->set_z(p.z());
}

// "ZMIN,ZMAX": two finite numbers, ZMIN <= ZMAX.
absl::StatusOr<v1::HeightBand> ParseBand(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  double low = 0.0, high = 0.0;
  if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &low) ||
      !absl::SimpleAtod(parts[1], &high) || !std::isfinite(low) || !std::isfinite(high)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--band: expected ZMIN,ZMAX (two numbers), got '", text, "'"));
  }
  if (low > high) {
    return absl::InvalidArgumentError(
        absl::StrCat("--band: ZMIN ", low, " must not exceed ZMAX ", high));
  }
  v1::HeightBand band;
  band.set_min_z(low);
  band.set_max_z(high);
  return band;
}

}  // namespace

void AddRegionArgs(CLI::App& cmd, RegionArgs& args, bool with_band) {
  cmd.add_option("--min", args.min, "Box corner X,Y,Z (metres)")->required();
  cmd.add_option("--max", args.max, "Box corner X,Y,Z (metres)")->required();
  cmd.add_option("--ref", args.ref, "Reference submap (default: anchor of the largest component)");
  cmd.add_option("--resolution", args.resolution, "Voxel / cell size, metres (0 = finest)");
  if (with_band) {
    cmd.add_option("--band", args.band,
                   "Height band ZMIN,ZMAX projected, metres (default: the box's z range)");
  }
}

absl::StatusOr<alignment::Box> BoxFromArgs(const RegionArgs& args) {
  absl::StatusOr<Eigen::Vector3d> min = ParseVec3(args.min);
  if (!min.ok()) return absl::InvalidArgumentError(absl::StrCat("--min: ", min.status().message()));
  absl::StatusOr<Eigen::Vector3d> max = ParseVec3(args.max);
  if (!max.ok()) return absl::InvalidArgumentError(absl::StrCat("--max: ", max.status().message()));
  for (int i = 0; i < 3; ++i) {
    if ((*min)[i] > (*max)[i]) {
      return absl::InvalidArgumentError(
          absl::StrCat("--min must not exceed --max on any axis (axis ", std::string(1, "xyz"[i]),
                       ": ", (*min)[i], " > ", (*max)[i], ")"));
    }
  }
  return alignment::Box::FromCorners(*min, *max);
}

absl::StatusOr<v1::QueryGrid2DRequest> GridRequestFromArgs(const RegionArgs& args) {
  absl::StatusOr<alignment::Box> box = BoxFromArgs(args);
  if (!box.ok()) return box.status();
  if (!std::isfinite(args.resolution) || args.resolution < 0) {
    return absl::InvalidArgumentError(
        "--resolution must be >= 0 (0 = finest of the merged submaps)");
  }
  v1::QueryGrid2DRequest request;
  *request.mutable_box() = BoxToProto(*box);
  request.set_reference_submap_id(args.ref);
  request.set_resolution(args.resolution);
  if (!args.band.empty()) {
    absl::StatusOr<v1::HeightBand> band = ParseBand(args.band);
    if (!band.ok()) return band.status();
    *request.mutable_band() = *band;
  }
  return request;
}

v1::Box BoxToProto(const alignment::Box& box) {
  v1::Box out;
  SetVec3(box.min, out.mutable_min());
  SetVec3(box.max, out.mutable_max());
  return out;
}

}  // namespace atlas::client
