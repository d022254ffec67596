#include "octree_nodes.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace atlas::alignment::internal {
namespace {

using TreeImpl = octomap::OcTreeBaseImpl<octomap::OcTreeNode, octomap::AbstractOccupancyOcTree>;

// OctoMap 1.9 has no public way to create the root of an empty tree (it only does so inside
// updateNode / setNodeValue, which would also create a full path down to one voxel). A pointer
// to a protected member, formed inside a derived class, is legal to apply to any base object.
struct TreeAccess : octomap::OcTree {
  static octomap::OcTreeNode* TreeImpl::*Root() { return &TreeAccess::root; }
  static size_t TreeImpl::*Size() { return &TreeAccess::tree_size; }
  static bool TreeImpl::*SizeChanged() { return &TreeAccess::size_changed; }
};

// Same trick for a node's children array (protected in OcTreeDataNode).
struct NodeAccess : octomap::OcTreeNode {
  static octomap::AbstractOcTreeNode** octomap::OcTreeDataNode<float>::*Children() {
    return &NodeAccess::children;
  }
};

int ClampKey(double k) {
  if (k < 0.0) return 0;
  if (k > kMaxKey) return kMaxKey;
  return static_cast<int>(k);
}

void FillRecurs(octomap::OcTree& tree, octomap::OcTreeNode* node, bool just_created, int depth,
                const std::array<int, 3>& base, const KeyBox& keys, float log_odds) {
  const int size = NodeSize(depth);
  const std::array<int, 3> hi{base[0] + size - 1, base[1] + size - 1, base[2] + size - 1};
  if (keys.Covers(base, hi)) {
    DeleteDescendants(tree, node);
    node->setLogOdds(log_odds);
    return;
  }
  // Only partly inside: a known leaf keeps its value outside the box, so split it first.
  if (!just_created && !tree.nodeHasChildren(node)) tree.expandNode(node);
  const int half = size / 2;
  for (unsigned int i = 0; i < 8; ++i) {
    const std::array<int, 3> child_base{base[0] + ((i & 1) ? half : 0),
                                        base[1] + ((i & 2) ? half : 0),
                                        base[2] + ((i & 4) ? half : 0)};
    const std::array<int, 3> child_hi{child_base[0] + half - 1, child_base[1] + half - 1,
                                      child_base[2] + half - 1};
    if (!keys.Intersects(child_base, child_hi)) continue;
    if (tree.nodeChildExists(node, i)) {
      FillRecurs(tree, tree.getNodeChild(node, i), false, depth + 1, child_base, keys, log_odds);
    } else {
      FillRecurs(tree, tree.createNodeChild(node, i), true, depth + 1, child_base, keys, log_odds);
    }
  }
}

void BoundsRecurs(const octomap::OcTree& tree, const octomap::OcTreeNode* node, int depth,
                  const std::array<int, 3>& base, KeyBox& bounds) {
  const int size = NodeSize(depth);
  const std::array<int, 3> hi{base[0] + size - 1, base[1] + size - 1, base[2] + size - 1};
  if (!bounds.Empty() && bounds.Covers(base, hi)) return;  // cannot grow the bounds
  if (!tree.nodeHasChildren(node)) {
    for (int a = 0; a < 3; ++a) {
      bounds.min[a] = std::min(bounds.min[a], base[a]);
      bounds.max[a] = std::max(bounds.max[a], hi[a]);
    }
    return;
  }
  const int half = size / 2;
  for (unsigned int i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    const std::array<int, 3> child_base{base[0] + ((i & 1) ? half : 0),
                                        base[1] + ((i & 2) ? half : 0),
                                        base[2] + ((i & 4) ? half : 0)};
    BoundsRecurs(tree, tree.getNodeChild(node, i), depth + 1, child_base, bounds);
  }
}

// Returns true when `node` is a leaf after the pass.
bool FinalizeRecurs(octomap::OcTree& tree, octomap::OcTreeNode* node, size_t& nodes) {
  ++nodes;
  if (!tree.nodeHasChildren(node)) return true;
  bool all_leaves = true;
  int count = 0;
  float max_value = -std::numeric_limits<float>::max();
  float first = 0.0f;
  bool equal = true;
  for (unsigned int i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    octomap::OcTreeNode* child = tree.getNodeChild(node, i);
    all_leaves = FinalizeRecurs(tree, child, nodes) && all_leaves;
    const float v = child->getLogOdds();
    if (count == 0) first = v;
    equal = equal && v == first;
    max_value = std::max(max_value, v);
    ++count;
  }
  node->setLogOdds(max_value);
  // Same condition as OctoMap's isNodeCollapsible (8 leaf children of equal value); pruneNode
  // checks it again and frees the children.
  if (count == 8 && all_leaves && equal && tree.pruneNode(node)) {
    nodes -= 8;
    return true;
  }
  return false;
}

}  // namespace

KeyBox KeysWithCentreInside(double resolution, const Box& box) {
  KeyBox keys;
  if (box.Empty()) return KeyBox::None();
  for (int a = 0; a < 3; ++a) {
    // centre(k) = (k - origin + 0.5) * res >= min  <=>  k >= min / res - 0.5 + origin.
    const double lo = std::ceil(box.min[a] / resolution - 0.5) + kKeyOrigin;
    const double hi = std::floor(box.max[a] / resolution - 0.5) + kKeyOrigin;
    if (hi < 0.0 || lo > kMaxKey || lo > hi) {
      return KeyBox::None();
    }
    keys.min[a] = ClampKey(lo);
    keys.max[a] = ClampKey(hi);
  }
  return keys;
}

KeyBox KeysTouching(double resolution, const Box& box) {
  KeyBox keys;
  if (box.Empty()) return KeyBox::None();
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(box.min[a] / resolution) + kKeyOrigin;
    const double hi = std::floor(box.max[a] / resolution) + kKeyOrigin;
    if (hi < 0.0 || lo > kMaxKey) {
      return KeyBox::None();
    }
    keys.min[a] = ClampKey(lo);
    keys.max[a] = ClampKey(hi);
  }
  return keys;
}

Box BoxOfKeys(double resolution, const std::array<int, 3>& lo, const std::array<int, 3>& hi) {
  Box box;
  for (int a = 0; a < 3; ++a) {
    box.min[a] = static_cast<double>(lo[a] - kKeyOrigin) * resolution;
    box.max[a] = static_cast<double>(hi[a] + 1 - kKeyOrigin) * resolution;
  }
  return box;
}

octomap::OcTreeNode* EnsureRoot(octomap::OcTree& tree, bool* created) {
  octomap::OcTreeNode*& root = tree.*TreeAccess::Root();
  const bool make = root == nullptr;
  if (make) {
    root = new octomap::OcTreeNode();
    tree.*TreeAccess::Size() += 1;
    tree.*TreeAccess::SizeChanged() = true;
  }
  if (created != nullptr) *created = make;
  return root;
}

void DeleteDescendants(octomap::OcTree& tree, octomap::OcTreeNode* node) {
  octomap::AbstractOcTreeNode**& children = node->*NodeAccess::Children();
  if (children == nullptr) return;
  for (unsigned int i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    DeleteDescendants(tree, tree.getNodeChild(node, i));
    tree.deleteNodeChild(node, i);
  }
  // deleteNodeChild leaves the (now empty) child array; a node must not be deleted with one.
  delete[] children;
  children = nullptr;
}

void FillKeyBox(octomap::OcTree& tree, const KeyBox& keys, float log_odds) {
  if (keys.Empty()) return;
  bool created = false;
  octomap::OcTreeNode* root = EnsureRoot(tree, &created);
  FillRecurs(tree, root, created, 0, {0, 0, 0}, keys, log_odds);
}

octomap::OcTreeNode* TouchVoxel(octomap::OcTree& tree, const octomap::OcTreeKey& key,
                                bool* created) {
  bool just_created = false;
  octomap::OcTreeNode* node = EnsureRoot(tree, &just_created);
  for (int depth = 0; depth < kTreeDepth; ++depth) {
    const int bit = kTreeDepth - 1 - depth;
    const unsigned int idx =
        ((key[0] >> bit) & 1) | (((key[1] >> bit) & 1) << 1) | (((key[2] >> bit) & 1) << 2);
    if (tree.nodeChildExists(node, idx)) {
      node = tree.getNodeChild(node, idx);
      just_created = false;
    } else if (!just_created && !tree.nodeHasChildren(node)) {
      // A known leaf coarser than one voxel: split it so the voxel keeps the leaf's value.
      tree.expandNode(node);
      node = tree.getNodeChild(node, idx);
    } else {
      node = tree.createNodeChild(node, idx);
      just_created = true;
    }
  }
  *created = just_created;
  return node;
}

KeyBox KnownKeyBounds(const octomap::OcTree& tree) {
  KeyBox bounds;
  bounds.min = {kMaxKey + 1, kMaxKey + 1, kMaxKey + 1};
  bounds.max = {-1, -1, -1};
  if (tree.getRoot() != nullptr) BoundsRecurs(tree, tree.getRoot(), 0, {0, 0, 0}, bounds);
  return bounds;
}

Box KnownBounds(const octomap::OcTree& tree) {
  const KeyBox keys = KnownKeyBounds(tree);
  if (keys.Empty()) return Box();
  return BoxOfKeys(tree.getResolution(), keys.min, keys.max);
}

void UpdateInnerAndPrune(octomap::OcTree& tree) {
  octomap::OcTreeNode* root = tree.getRoot();
  if (root == nullptr) return;
  size_t nodes = 0;
  FinalizeRecurs(tree, root, nodes);
  tree.*TreeAccess::Size() = nodes;
  tree.*TreeAccess::SizeChanged() = true;
}

void MoveChild(octomap::OcTreeNode* from, octomap::OcTreeNode* to, unsigned int index) {
  octomap::AbstractOcTreeNode**& from_children = from->*NodeAccess::Children();
  octomap::AbstractOcTreeNode**& to_children = to->*NodeAccess::Children();
  if (to_children == nullptr) {
    // As OctoMap's allocNodeChildren: freed with delete[] by pruneNode / deleteNodeRecurs.
    to_children = new octomap::AbstractOcTreeNode*[8];
    for (int i = 0; i < 8; ++i) to_children[i] = nullptr;
  }
  to_children[index] = from_children[index];
  from_children[index] = nullptr;
}

void SortKeepMax(std::vector<MortonVoxel>& voxels) {
  std::sort(voxels.begin(), voxels.end(), [](const MortonVoxel& a, const MortonVoxel& b) {
    return a.code < b.code || (a.code == b.code && a.log_odds > b.log_odds);
  });
  // The first of each run of equal codes holds the run's maximum.
  voxels.erase(
      std::unique(voxels.begin(), voxels.end(),
                  [](const MortonVoxel& a, const MortonVoxel& b) { return a.code == b.code; }),
      voxels.end());
}

void BuildFromSortedVoxels(octomap::OcTree& tree, const std::vector<MortonVoxel>& voxels,
                           StopPoller* stop) {
  if (voxels.empty()) return;
  assert(tree.getRoot() == nullptr);
  std::array<octomap::OcTreeNode*, kTreeDepth + 1> path{};
  path[0] = EnsureRoot(tree);
  uint64_t previous = 0;
  bool first = true;
  for (const MortonVoxel& voxel : voxels) {
    if (stop != nullptr && stop->Stop()) return;
    int depth = 0;  // first depth whose node is not shared with the previous voxel's path
    if (!first) {
      const uint64_t diff = voxel.code ^ previous;
      assert(diff != 0);                                   // sorted without duplicates
      const int level = (63 - __builtin_clzll(diff)) / 3;  // key bit where the paths split
      depth = kTreeDepth - 1 - level;
    }
    for (int d = depth; d < kTreeDepth; ++d) {
      const unsigned int idx =
          static_cast<unsigned int>(voxel.code >> (3 * (kTreeDepth - 1 - d))) & 7u;
      path[d + 1] = tree.createNodeChild(path[d], idx);
    }
    path[kTreeDepth]->setLogOdds(voxel.log_odds);
    previous = voxel.code;
    first = false;
  }
}

void DeleteBareRoot(octomap::OcTree& tree) {
  octomap::OcTreeNode* root = tree.getRoot();
  if (root != nullptr && !tree.nodeHasChildren(root)) tree.clear();
}

void CopyOccupancyParams(const octomap::OcTree& from, octomap::OcTree& to) {
  to.setProbHit(from.getProbHit());
  to.setProbMiss(from.getProbMiss());
  to.setOccupancyThres(from.getOccupancyThres());
  to.setClampingThresMin(from.getClampingThresMin());
  to.setClampingThresMax(from.getClampingThresMax());
}

}  // namespace atlas::alignment::internal
