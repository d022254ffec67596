// The atlas graph as the server sees it: submaps (nodes), edges, connected components and each
// submap's pose in its component's frame.
//
// Components are the connected parts of the graph over usable edges (storage::IsUsable: accepted
// or unverified; edge direction does not matter). A component's anchor is the submap an admin
// pinned most recently among its members (AtlasDb::ListAnchorPins), else its earliest-uploaded
// submap; the component's frame is the anchor's frame and component_id = anchor id.
//
// Poses T_component_submap follow a maximum spanning tree over edge quality (edge_quality.h),
// grown from the anchor (Prim): each submap is placed through the best edge that reaches it from
// the part already placed, so a weak edge that disagrees around a cycle does not move anything.
// Across edge (from, to) with T_from_to: T_c_to = T_c_from * T_from_to, and backwards
// T_c_from = T_c_to * T_from_to^-1. Edges off the tree (cycle closures) stay in `edges`.
//
// The pose-graph optimisation (pose_graph_optimizer.h) refines these poses with every edge and
// stores them as a versioned PoseSet. A component whose inputs (anchor, members at their
// versions, usable edges) are exactly those the newest set was computed from takes the set's
// poses, so each component's poses come from one source: the optimised set, or the spanning tree
// until the optimisation has caught up with a change, such as an edge refined, rejected or added.
// Edges the set marks suspect (pose_graph_optimizer.h) are left out of components and the
// spanning tree, unless an admin pinned them since.
//
// Thread safety: value type built by a free function; thread-compatible (immutable once built,
// so a const GraphModel may be read from many threads).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "atlas/alignment/frames.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/storage/records.h"

namespace atlas::server {

struct GraphModel {
  struct Node {
    storage::SubmapRecord submap;
    std::string component_id;
    alignment::Transform T_component_submap = alignment::Transform::Identity();
    int tree_edge = -1;  // index into `edges` of the spanning-tree edge that placed it; -1 = anchor
    bool pose_optimised = false;  // the pose comes from the optimised set (else the tree)
  };
  struct ComponentInfo {
    std::string component_id;  // = anchor_submap_id
    std::string anchor_submap_id;
    bool anchor_pinned = false;           // chosen by an admin (else the earliest upload)
    std::vector<std::string> submap_ids;  // upload order
    bool poses_optimised = false;         // every member's pose comes from the optimised set
    // Fingerprint of what its optimisation depends on (anchor, members at their versions, usable
    // edges with their status and pin); a PoseSet stores the one it was computed from.
    int64_t inputs_fingerprint = 0;
  };

  std::vector<Node> nodes;                 // upload order
  std::vector<storage::EdgeRecord> edges;  // all stored edges, rejected ones included
  std::vector<ComponentInfo> components;   // ordered by their earliest member's upload order
  int64_t pose_version = 0;                // of the optimised set read (0 = none stored)
  // Edges left out as suspect by that set (usable and not pinned), by edge id.
  std::map<int64_t, storage::SuspectEdge> suspects;

  // nullptr when unknown.
  const Node* FindNode(const std::string& submap_id) const;
  const ComponentInfo* FindComponent(const std::string& component_id) const;
  // The component `submap_id` belongs to; nullptr for an unknown submap.
  const ComponentInfo* ComponentOf(const std::string& submap_id) const;
  // The component with the most submaps (ties: the earliest); nullptr for an empty graph.
  const ComponentInfo* Largest() const;
  // True when edges[index] is the spanning-tree edge that placed one of its ends.
  bool IsTreeEdge(size_t edge_index) const;
  // The suspect entry of the edge; nullptr when it is not suspect.
  const storage::SuspectEdge* SuspectOf(int64_t edge_id) const;

  std::map<std::string, size_t> node_index;  // submap id -> index into nodes
};

// `submaps` in upload order (as AtlasDb::ListLatestSubmaps returns them); `anchor_pins` oldest
// first (as AtlasDb::ListAnchorPins returns them). Edges whose ends are not among the submaps are
// kept in `edges` but ignored for components and poses; pins of unknown submaps are ignored.
// `pose_set`: the newest optimised set (AtlasDb::NewestPoseSet), or none.
GraphModel BuildGraphModel(std::vector<storage::SubmapRecord> submaps,
                           std::vector<storage::EdgeRecord> edges,
                           const std::vector<storage::AtlasDb::AnchorPin>& anchor_pins = {},
                           const storage::PoseSet& pose_set = {});

}  // namespace atlas::server
