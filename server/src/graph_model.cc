#include "atlas/server/graph_model.h"

#include <algorithm>
#include <numeric>
#include <queue>
#include <sstream>

#include "atlas/server/edge_quality.h"

namespace atlas::server {
namespace {

alignment::Transform ToTransform(const Eigen::Matrix4d& m) {
  alignment::Transform t = alignment::Transform::Identity();
  t.matrix() = m;
  return t;
}

struct UnionFind {
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  size_t Find(size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  // The smaller index (the earlier upload) stays the root, so a root is its set's first member.
  void Join(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;
  }
  std::vector<size_t> parent;
};

// One usable edge seen from one of its ends.
struct Arc {
  size_t other = 0;
  size_t edge_index = 0;
  alignment::Transform T_self_other = alignment::Transform::Identity();
};

struct Adjacency {
  std::vector<std::vector<Arc>> arcs;  // per node
  std::vector<EdgeQuality> quality;    // per edge (meaningful for usable edges only)
};

Adjacency UsableAdjacency(const GraphModel& model, UnionFind& sets) {
  Adjacency adjacency;
  adjacency.arcs.resize(model.nodes.size());
  adjacency.quality.resize(model.edges.size());
  for (size_t i = 0; i < model.edges.size(); ++i) {
    const storage::EdgeRecord& edge = model.edges[i];
    if (!storage::IsUsable(edge.status) || model.SuspectOf(edge.edge_id) != nullptr) continue;
    const auto from = model.node_index.find(edge.from_submap_id);
    const auto to = model.node_index.find(edge.to_submap_id);
    if (from == model.node_index.end() || to == model.node_index.end()) continue;
    if (from->second == to->second) continue;
    const alignment::Transform T_from_to = ToTransform(edge.T_from_to);
    adjacency.arcs[from->second].push_back({to->second, i, T_from_to});
    adjacency.arcs[to->second].push_back({from->second, i, T_from_to.inverse()});
    adjacency.quality[i] = QualityOf(edge);
    sets.Join(from->second, to->second);
  }
  return adjacency;
}

// Groups the nodes by set (ordered by each set's first member) and picks each set's anchor: the
// latest pin among its members, else its first member. Returns the anchor's node index per
// component.
std::vector<size_t> GroupComponents(GraphModel& model, UnionFind& sets,
                                    const std::vector<storage::AtlasDb::AnchorPin>& pins) {
  std::map<size_t, size_t> component_of_root;
  std::vector<size_t> anchors;
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const size_t root = sets.Find(i);
    auto [it, inserted] = component_of_root.emplace(root, model.components.size());
    if (inserted) {
      model.components.emplace_back();
      anchors.push_back(root);
    }
    model.components[it->second].submap_ids.push_back(model.nodes[i].submap.submap_id);
  }
  for (const auto& pin : pins) {  // oldest first: a later pin in the same component wins
    const auto node = model.node_index.find(pin.submap_id);
    if (node == model.node_index.end()) continue;
    const size_t component = component_of_root.at(sets.Find(node->second));
    anchors[component] = node->second;
    model.components[component].anchor_pinned = true;
  }
  for (size_t c = 0; c < model.components.size(); ++c) {
    GraphModel::ComponentInfo& component = model.components[c];
    component.anchor_submap_id = model.nodes[anchors[c]].submap.submap_id;
    component.component_id = component.anchor_submap_id;
    for (const std::string& id : component.submap_ids) {
      model.nodes[model.node_index.at(id)].component_id = component.component_id;
    }
  }
  return anchors;
}

// Prim's algorithm for a maximum spanning tree, grown from the anchor: always place the
// unplaced submap reached by the best edge from the placed part (ties: the older edge).
void PlaceFromAnchor(GraphModel& model, const Adjacency& adjacency, size_t anchor) {
  struct Candidate {
    EdgeQuality quality;
    size_t edge_index = 0;
    size_t from = 0;
    const Arc* arc = nullptr;
  };
  auto worse = [](const Candidate& a, const Candidate& b) {
    if (a.quality < b.quality) return true;
    if (b.quality < a.quality) return false;
    return a.edge_index > b.edge_index;
  };
  std::priority_queue<Candidate, std::vector<Candidate>, decltype(worse)> frontier(worse);
  std::vector<bool> placed(model.nodes.size(), false);
  auto place = [&](size_t node, const alignment::Transform& T_component_node, int tree_edge) {
    placed[node] = true;
    model.nodes[node].T_component_submap = T_component_node;
    model.nodes[node].tree_edge = tree_edge;
    for (const Arc& arc : adjacency.arcs[node]) {
      if (!placed[arc.other]) {
        frontier.push({adjacency.quality[arc.edge_index], arc.edge_index, node, &arc});
      }
    }
  };
  place(anchor, alignment::Transform::Identity(), -1);
  while (!frontier.empty()) {
    const Candidate best = frontier.top();
    frontier.pop();
    if (placed[best.arc->other]) continue;
    place(best.arc->other, model.nodes[best.from].T_component_submap * best.arc->T_self_other,
          static_cast<int>(best.edge_index));
  }
}

// Keeps the set's suspects that are still usable and not pinned.
void TakeSuspects(GraphModel& model, const storage::PoseSet& pose_set) {
  std::map<int64_t, const storage::EdgeRecord*> by_id;
  for (const storage::EdgeRecord& edge : model.edges) by_id[edge.edge_id] = &edge;
  for (const storage::SuspectEdge& suspect : pose_set.suspects) {
    const auto edge = by_id.find(suspect.edge_id);
    if (edge == by_id.end() || edge->second->pinned || !storage::IsUsable(edge->second->status)) {
      continue;
    }
    model.suspects[suspect.edge_id] = suspect;
  }
}

// FNV-1a: a fingerprint that stays the same across builds and restarts.
int64_t Fingerprint(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return static_cast<int64_t>(hash);
}

// Each component's inputs, fingerprinted, in one pass over the nodes and one over the edges.
void DescribeInputs(GraphModel& model) {
  std::map<std::string, std::ostringstream> texts;
  for (const GraphModel::ComponentInfo& component : model.components) {
    std::ostringstream& text = texts[component.component_id];
    text << component.anchor_submap_id << '|';
    for (const std::string& id : component.submap_ids) {
      text << id << '@' << model.FindNode(id)->submap.version << ',';
    }
  }
  for (const storage::EdgeRecord& edge : model.edges) {
    const GraphModel::Node* from = model.FindNode(edge.from_submap_id);
    if (!storage::IsUsable(edge.status) || from == nullptr) continue;
    texts[from->component_id] << '|' << edge.edge_id << ':' << static_cast<int>(edge.status) << ':'
                              << edge.pinned;
  }
  for (GraphModel::ComponentInfo& component : model.components) {
    component.inputs_fingerprint = Fingerprint(texts[component.component_id].str());
  }
}

// A component takes the set's poses when the set was computed from exactly its inputs: the same
// members at their versions, the same anchor and the same usable edges.
void TakeOptimisedPoses(GraphModel& model, const storage::PoseSet& pose_set) {
  std::map<std::string, std::vector<const storage::OptimisedPose*>> by_component;
  for (const storage::OptimisedPose& pose : pose_set.poses) {
    by_component[pose.component_id].push_back(&pose);
  }
  for (GraphModel::ComponentInfo& component : model.components) {
    const auto set = by_component.find(component.component_id);
    if (set == by_component.end() || set->second.size() != component.submap_ids.size()) continue;
    const bool same_members =
        std::all_of(set->second.begin(), set->second.end(), [&](const storage::OptimisedPose* p) {
          const GraphModel::Node* node = model.FindNode(p->submap_id);
          return node != nullptr && node->component_id == component.component_id &&
                 node->submap.version == p->submap_version &&
                 p->inputs_hash == component.inputs_fingerprint;
        });
    if (!same_members) continue;
    for (const storage::OptimisedPose* pose : set->second) {
      GraphModel::Node& node = model.nodes[model.node_index.at(pose->submap_id)];
      node.T_component_submap = ToTransform(pose->T_component_submap);
      node.pose_optimised = true;
    }
    component.poses_optimised = true;
  }
}

}  // namespace

const GraphModel::Node* GraphModel::FindNode(const std::string& submap_id) const {
  const auto it = node_index.find(submap_id);
  return it == node_index.end() ? nullptr : &nodes[it->second];
}

const GraphModel::ComponentInfo* GraphModel::FindComponent(const std::string& component_id) const {
  for (const auto& component : components) {
    if (component.component_id == component_id) return &component;
  }
  return nullptr;
}

const GraphModel::ComponentInfo* GraphModel::ComponentOf(const std::string& submap_id) const {
  const Node* node = FindNode(submap_id);
  return node == nullptr ? nullptr : FindComponent(node->component_id);
}

const GraphModel::ComponentInfo* GraphModel::Largest() const {
  const ComponentInfo* best = nullptr;
  for (const auto& component : components) {
    if (best == nullptr || component.submap_ids.size() > best->submap_ids.size()) best = &component;
  }
  return best;
}

bool GraphModel::IsTreeEdge(size_t edge_index) const {
  if (edge_index >= edges.size()) return false;
  for (const std::string* end :
       {&edges[edge_index].from_submap_id, &edges[edge_index].to_submap_id}) {
    const Node* node = FindNode(*end);
    if (node != nullptr && node->tree_edge == static_cast<int>(edge_index)) return true;
  }
  return false;
}

const storage::SuspectEdge* GraphModel::SuspectOf(int64_t edge_id) const {
  const auto it = suspects.find(edge_id);
  return it == suspects.end() ? nullptr : &it->second;
}

GraphModel BuildGraphModel(std::vector<storage::SubmapRecord> submaps,
                           std::vector<storage::EdgeRecord> edges,
                           const std::vector<storage::AtlasDb::AnchorPin>& anchor_pins,
                           const storage::PoseSet& pose_set) {
  GraphModel model;
  model.edges = std::move(edges);
  model.pose_version = pose_set.pose_version;
  TakeSuspects(model, pose_set);
  model.nodes.reserve(submaps.size());
  for (auto& submap : submaps) {
    if (model.node_index.count(submap.submap_id) > 0) continue;  // defensive: one node per id
    model.node_index[submap.submap_id] = model.nodes.size();
    model.nodes.push_back(
        GraphModel::Node{std::move(submap), {}, alignment::Transform::Identity(), -1, false});
  }
  UnionFind sets(model.nodes.size());
  const Adjacency adjacency = UsableAdjacency(model, sets);
  for (const size_t anchor : GroupComponents(model, sets, anchor_pins)) {
    PlaceFromAnchor(model, adjacency, anchor);
  }
  DescribeInputs(model);
  TakeOptimisedPoses(model, pose_set);
  return model;
}

}  // namespace atlas::server
