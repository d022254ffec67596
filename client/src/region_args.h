// The options shared by atlasctl's region, grid and render subcommands: the box corners, the
// reference submap, the resolution and (grid, render) the height band, checked before any call.
//
// Thread safety: free functions; RegionArgs is a value type.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/v1/atlas.pb.h"

namespace atlas::client {

struct RegionArgs {
  std::string min;          // "X,Y,Z", metres
  std::string max;          // "X,Y,Z", metres
  std::string ref;          // reference submap; empty = anchor of the largest component
  double resolution = 0.0;  // metres; 0 = finest of the merged submaps
  std::string band;         // "ZMIN,ZMAX", metres; empty = the box's z range (grid, render)
};

// --min, --max (required), --ref, --resolution; with_band adds --band.
void AddRegionArgs(CLI::App& cmd, RegionArgs& args, bool with_band = true);

// The box of --min / --max: INVALID_ARGUMENT naming the option or the axis where min > max.
absl::StatusOr<alignment::Box> BoxFromArgs(const RegionArgs& args);

// A QueryGrid2D request (without heights or sources); INVALID_ARGUMENT as BoxFromArgs, or for a
// bad --resolution or --band.
absl::StatusOr<v1::QueryGrid2DRequest> GridRequestFromArgs(const RegionArgs& args);

// A proto box from corners.
v1::Box BoxToProto(const alignment::Box& box);

}  // namespace atlas::client
