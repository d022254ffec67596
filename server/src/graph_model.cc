#include "atlas/server/graph_model.h"

#include <deque>
#include <numeric>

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
  // The smaller index (the earlier upload) stays the root, so a root is its set's anchor.
  void Join(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;
  }
  std::vector<size_t> parent;
};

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

const GraphModel::ComponentInfo* GraphModel::Largest() const {
  const ComponentInfo* best = nullptr;
  for (const auto& component : components) {
    if (best == nullptr || component.submap_ids.size() > best->submap_ids.size()) best = &component;
  }
  return best;
}

GraphModel BuildGraphModel(std::vector<storage::SubmapRecord> submaps,
                           std::vector<storage::EdgeRecord> edges) {
  GraphModel model;
  model.edges = std::move(edges);
  model.nodes.reserve(submaps.size());
  for (auto& submap : submaps) {
    if (model.node_index.count(submap.submap_id) > 0) continue;  // defensive: one node per id
    model.node_index[submap.submap_id] = model.nodes.size();
    model.nodes.push_back(
        GraphModel::Node{std::move(submap), {}, alignment::Transform::Identity()});
  }
  const size_t n = model.nodes.size();

  // Adjacency over usable (accepted or unverified) edges whose two ends exist.
  struct Arc {
    size_t other;
    alignment::Transform T_self_other;
  };
  std::vector<std::vector<Arc>> arcs(n);
  UnionFind sets(n);
  for (const auto& edge : model.edges) {
    if (!storage::IsUsable(edge.status)) continue;
    const auto from = model.node_index.find(edge.from_submap_id);
    const auto to = model.node_index.find(edge.to_submap_id);
    if (from == model.node_index.end() || to == model.node_index.end()) continue;
    if (from->second == to->second) continue;
    const alignment::Transform T_from_to = ToTransform(edge.T_from_to);
    arcs[from->second].push_back({to->second, T_from_to});
    arcs[to->second].push_back({from->second, T_from_to.inverse()});
    sets.Join(from->second, to->second);
  }

  // Components in anchor order: the root of each set is its earliest member.
  std::map<size_t, size_t> component_of_root;
  for (size_t i = 0; i < n; ++i) {
    const size_t root = sets.Find(i);
    auto [it, inserted] = component_of_root.emplace(root, model.components.size());
    if (inserted) {
      const std::string& anchor = model.nodes[root].submap.submap_id;
      model.components.push_back({anchor, anchor, {}});
    }
    model.components[it->second].submap_ids.push_back(model.nodes[i].submap.submap_id);
    model.nodes[i].component_id = model.components[it->second].component_id;
  }

  // Poses: breadth-first from each anchor.
  std::vector<bool> placed(n, false);
  for (const auto& [root, component_index] : component_of_root) {
    (void)component_index;
    std::deque<size_t> frontier{root};
    placed[root] = true;
    model.nodes[root].T_component_submap = alignment::Transform::Identity();
    while (!frontier.empty()) {
      const size_t current = frontier.front();
      frontier.pop_front();
      for (const Arc& arc : arcs[current]) {
        if (placed[arc.other]) continue;
        placed[arc.other] = true;
        model.nodes[arc.other].T_component_submap =
            model.nodes[current].T_component_submap * arc.T_self_other;
        frontier.push_back(arc.other);
      }
    }
  }
  return model;
}

}  // namespace atlas::server
