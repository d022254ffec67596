// The cheap global signature of a prepared map (MapSignature), for ranking candidate pairs
// before aligning them. Built from the leveled working cloud, so it does not change when the map
// turns about the vertical or moves:
//   - heights of occupied cells above the map's lowest occupied level (its 2nd percentile, not
//     a fitted floor: maps often have none), 10 cm bins from 0 to 4 m plus one bin above;
//   - elevation of the surface normals, |n_z| in 10 bins (walls near 0, floors near 1).
// Each part holds half of the histogram's mass. Similarity is the histogram intersection.
//
// Thread safety: free functions, safe to call concurrently.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "atlas/alignment/aligner.h"

namespace atlas::alignment {

// points and normals in a leveled frame (up = z); zero normals are skipped.
MapSignature ComputeSignature(const std::vector<Eigen::Vector3f>& points_level,
                              const std::vector<Eigen::Vector3f>& normals_level, double resolution);

}  // namespace atlas::alignment
