// The information (inverse covariance over rx, ry, rz [rad], tx, ty, tz [m]) edges are weighted
// with in the pose-graph optimisation.
//
// Alignment edges carry the aligner's own estimate from its ICP residuals. Edges without one get
// a documented heuristic:
//   manual       an admin's link:      sigma 0.2 deg, 0.02 m;
//   relative     a robot's given pose: sigma 1 deg,   0.10 m;
//   odometry     a robot's odometry:   sigma 2 deg,   0.20 m;
//   other        an alignment edge without an estimate: sigma 0.5 deg, 0.05 m, widened by the
//                verification score's shortfall (a score of 1 of 2 doubles the sigmas).
// For the optimisation every matrix is then conditioned: no direction is trusted more than the
// floor sigmas (ICP information counts every point as independent and is far too confident) or
// less than 1000 times them (so every direction stays defined), and an unverified edge counts
// a ninth (sigma x 3).
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <string>

#include "atlas/storage/records.h"

namespace atlas::server {

// The heuristic information of an edge of `method` without an estimate of its own.
storage::Information6d HeuristicInformation(const std::string& method,
                                            double verification_score = 2.0);
// The stored information, or the heuristic one when none is stored.
storage::Information6d InformationOf(const storage::EdgeRecord& edge);
// InformationOf(edge), conditioned as described above.
storage::Information6d ConditionedInformation(const storage::EdgeRecord& edge,
                                              double min_rotation_sigma_rad,
                                              double min_translation_sigma_m);

}  // namespace atlas::server
