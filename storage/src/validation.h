// Checks of caller-supplied records before anything is written: INVALID_ARGUMENT naming the
// record and what is wrong with it.
//
// Thread safety: stateless functions; safe from any thread.
#pragma once

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "atlas/storage/records.h"

namespace atlas::storage::internal {

bool IsKnownEdgeStatus(EdgeStatus status);
bool IsKnownJobState(JobState state);
bool IsKnownJobKind(JobKind kind);

// Ids, format, a positive resolution, a finite box and transform, a known hint kind, and a
// reference for a relative hint.
absl::Status ValidateSubmap(const SubmapRecord& submap);
// Ids present and different, a known status, a finite transform and information matrix.
absl::Status ValidateEdge(const EdgeRecord& edge);
// A superseded edge names the edge that replaced it (superseded_by > 0, not itself); any other
// status names none (0). `what` names the write in the message.
absl::Status ValidateSupersededBy(std::string_view what, int64_t edge_id, EdgeStatus status,
                                  int64_t superseded_by);

}  // namespace atlas::storage::internal
