// The edge a robot's pose hint gives (hint_edges.h), stored at the start of the job so the
// submap joins its reference (or its robot's previous submap) before any alignment runs. The
// stored edge names both ends' versions.
//
// Thread safety: free function run by the job's worker thread.
#pragma once

#include <optional>

#include "absl/status/statusor.h"
#include "atlas/server/job_context.h"
#include "atlas/storage/records.h"

namespace atlas::server {

// Reports the stage ("link: relative to R" / "link: odometry after P"), stores the edge and
// publishes the graph, all under the database lock. nullopt when the hint gives no edge (an
// unknown pose, or the robot's first odometry submap).
absl::StatusOr<std::optional<storage::EdgeRecord>> StoreGivenEdge(JobContext& context);

}  // namespace atlas::server
