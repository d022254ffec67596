// The atlas graph as Graphviz DOT text for people:
//   - one cluster per component, its anchor drawn bold (and marked "anchor", "pinned" when an
//     admin chose it);
//   - nodes filled with one colour per robot, explained by a legend cluster;
//   - edges labelled with their id, method and score (verification, overlap), styled by status:
//     accepted solid (bold when it is a spanning-tree edge that places a submap), unverified
//     dashed orange, superseded dotted grey, rejected dashed grey.
// Node ids in the DOT text are "s<index>", so no submap id can collide with the legend's nodes;
// the submap id is the label.
//
// Thread safety: free function; thread-safe.
#pragma once

#include <string>

#include "atlas/server/graph_model.h"

namespace atlas::server {

std::string WriteDot(const GraphModel& graph);

}  // namespace atlas::server
