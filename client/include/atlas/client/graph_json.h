// The atlas graph and its edges as JSON for scripts:
//   {"nodes": [{"id", "robot", "version", "component", "pose": 16 numbers}],
//    "edges": [EDGE],
//    "components": [{"id", "anchor", "anchor_pinned", "submaps": []}]}
//   EDGE = {"id", "from", "to", "transform": 16 numbers, "method", "status", "scores": {},
//           "from_version", "to_version", "pinned", "information": 36 numbers or [],
//           "superseded_by", "created_unix_ms"}
// pose = T_component_submap (the submap's frame -> its component's frame), transform = T_from_to
// (to's coordinates -> from's frame); both row-major as on the wire. status is one of
// "accepted", "rejected", "superseded", "unverified".
//
// Thread safety: free function, safe to call concurrently.
#pragma once

#include <string>
#include <vector>

#include "atlas/v1/atlas.pb.h"

namespace atlas::client {

// "accepted", "rejected", "superseded", "unverified" or "unspecified".
std::string EdgeStatusName(v1::EdgeStatus status);

// Serialized JSON; indent < 0 = one line.
std::string GraphToJson(const v1::GetGraphResponse& graph, int indent = 2);
// {"edges": [EDGE]}.
std::string EdgesToJson(const std::vector<v1::GraphEdge>& edges, int indent = 2);

}  // namespace atlas::client
