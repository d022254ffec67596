// Edges that follow from the robots' own pose hints (thesis section 9.3.2), a pure function of the
// stored submaps, and the method names every edge carries:
//   relative: from = reference, to = submap, T_from_to = T_reference_submap, method "relative".
//   odometry: from = the same robot's previous submap that also has an odometry hint (upload
//             order), to = submap, T_prev_new = inv(T_odom_prev) * T_odom_new, method "odometry".
//   manual:   an admin's link; alignment edges carry the aligner's method ("default", ...), and
//             refined edges "refine:" + method.
// Unknown poses give no hint edge (the job's alignment adds those).
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "atlas/storage/records.h"

namespace atlas::server {

inline constexpr char kRelativeMethod[] = "relative";
inline constexpr char kOdometryMethod[] = "odometry";
inline constexpr char kManualMethod[] = "manual";
inline constexpr char kRefinePrefix[] = "refine:";

// True for an edge given by a robot's hint or an admin, false for one found by alignment.
bool IsGivenEdgeMethod(const std::string& method);

// The hint edge owned by submaps[index] (at most one). `submaps`: latest versions in upload
// order (as AtlasDb::ListLatestSubmaps returns them).
std::vector<storage::EdgeRecord> OwnHintEdges(const std::vector<storage::SubmapRecord>& submaps,
                                              size_t index);

// The index of the first later submap of the same robot whose odometry hint links it to
// submaps[index] (its odometry successor), or -1.
int OdometrySuccessor(const std::vector<storage::SubmapRecord>& submaps, size_t index);

}  // namespace atlas::server
