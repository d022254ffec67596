// The inside of a PreparedMap: what one pipeline family derived from one map, plus what every
// family offers (size, signature). Private to the library.
//
// Thread safety: immutable once built (PreparedMap holds it as shared_ptr<const Data>).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "atlas/alignment/aligner.h"
#include "thesis_map.h"
#include "yaw_map.h"

namespace atlas::alignment {

struct PreparedMap::Data {
  std::string method;            // the Aligner's method when it was prepared
  double resolution = 0.0;       // of the source octree, metres
  uint64_t occupied_voxels = 0;  // pruned leaves count for every voxel they cover
  MapSignature signature;
  uint64_t size_bytes = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of the occupied cells, map frame
  // Exactly one is set: the default pipeline's or the thesis pipelines' preparation.
  std::unique_ptr<const YawMap> yaw;
  std::unique_ptr<const ThesisMap> thesis;
};

}  // namespace atlas::alignment
