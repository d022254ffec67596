// Private helpers for walking and building OctoMap trees node by node, shared by the codec,
// cloud, transform, merge and region builder. OctoMap 1.9 exposes the node API
// (nodeHasChildren / getNodeChild / createNodeChild / expandNode / deleteNodeChild) publicly;
// these helpers add what it lacks: leaves with their key range, filling an axis-aligned key box
// at the coarsest depth that fits, and creating the root of an empty tree.
//
// Key convention (OctoMap's): a tree has 16 levels; the voxel with key k spans
// [(k - 32768) * res, (k - 32767) * res) on each axis. A node at depth d (root = 0) covers the
// 2^(16 - d) keys starting at its base key; child i adds half the size on x if bit 0 of i is set,
// on y for bit 1 and on z for bit 2 (OctoMap's computeChildIdx).
//
// Thread safety: functions taking a const tree are safe to call concurrently; the others modify
// their tree, which must not be used by another thread meanwhile.
#pragma once

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "atlas/alignment/box.h"

namespace atlas::alignment::internal {

constexpr int kTreeDepth = 16;
constexpr int kKeyOrigin = 32768;  // key of the voxel whose minimum corner is the origin
constexpr int kMaxKey = 65535;

// Inclusive integer key range per axis. Empty when min > max on some axis.
struct KeyBox {
  std::array<int, 3> min{0, 0, 0};
  std::array<int, 3> max{kMaxKey, kMaxKey, kMaxKey};

  // A box that holds no key (min > max).
  static KeyBox None() {
    KeyBox keys;
    keys.min = {1, 1, 1};
    keys.max = {0, 0, 0};
    return keys;
  }
  bool Empty() const { return min[0] > max[0] || min[1] > max[1] || min[2] > max[2]; }
  bool Intersects(const std::array<int, 3>& lo, const std::array<int, 3>& hi) const {
    for (int a = 0; a < 3; ++a) {
      if (hi[a] < min[a] || lo[a] > max[a]) return false;
    }
    return true;
  }
  bool Covers(const std::array<int, 3>& lo, const std::array<int, 3>& hi) const {
    for (int a = 0; a < 3; ++a) {
      if (lo[a] < min[a] || hi[a] > max[a]) return false;
    }
    return true;
  }
  KeyBox Intersect(const KeyBox& other) const {
    KeyBox out;
    for (int a = 0; a < 3; ++a) {
      out.min[a] = std::max(min[a], other.min[a]);
      out.max[a] = std::min(max[a], other.max[a]);
    }
    return out;
  }
};

inline int NodeSize(int depth) { return 1 << (kTreeDepth - depth); }

// Keys whose voxel centre lies inside `box` (metres, tree frame), clamped to the key range.
KeyBox KeysWithCentreInside(double resolution, const Box& box);
// Keys whose voxel cube meets `box`, clamped to the key range.
KeyBox KeysTouching(double resolution, const Box& box);
// The metric cube of a key range.
Box BoxOfKeys(double resolution, const std::array<int, 3>& lo, const std::array<int, 3>& hi);

inline double KeyToCoord(double resolution, int key) {
  return (static_cast<double>(key - kKeyOrigin) + 0.5) * resolution;
}

inline octomap::OcTreeKey MakeKey(int x, int y, int z) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                            static_cast<octomap::key_type>(z));
}

// Calls f(node, base_key, depth) for every leaf (any depth) whose key range meets `bbx`
// (every leaf when bbx is null), in depth-first child order.
template <class F>
void ForEachLeafRecurs(const octomap::OcTree& tree, const octomap::OcTreeNode* node, int depth,
                       const std::array<int, 3>& base, const KeyBox* bbx, F& f) {
  if (!tree.nodeHasChildren(node)) {
    f(*node, base, depth);
    return;
  }
  const int half = NodeSize(depth + 1);
  for (unsigned int i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    const std::array<int, 3> child_base{base[0] + ((i & 1) ? half : 0),
                                        base[1] + ((i & 2) ? half : 0),
                                        base[2] + ((i & 4) ? half : 0)};
    if (bbx != nullptr) {
      const std::array<int, 3> child_max{child_base[0] + half - 1, child_base[1] + half - 1,
                                         child_base[2] + half - 1};
      if (!bbx->Intersects(child_base, child_max)) continue;
    }
    ForEachLeafRecurs(tree, tree.getNodeChild(node, i), depth + 1, child_base, bbx, f);
  }
}

template <class F>
void ForEachLeaf(const octomap::OcTree& tree, const KeyBox* bbx, F f) {
  const octomap::OcTreeNode* root = tree.getRoot();
  if (root == nullptr) return;
  if (bbx != nullptr && bbx->Empty()) return;
  ForEachLeafRecurs(tree, root, 0, {0, 0, 0}, bbx, f);
}

// Asks an optional stop request once per kWorkPerPoll units of work (voxels or samples), so that
// a long loop can give up quickly without paying for the question at every step. Once the
// request answered true it stays stopped.
class StopPoller {
 public:
  static constexpr size_t kWorkPerPoll = 4096;
  explicit StopPoller(const std::function<bool()>& request) : request_(request) {}
  // Counts `work` units; true once stopped.
  bool Stop(size_t work = 1) {
    if (stopped_ || !request_) return stopped_;
    pending_ += work;
    if (pending_ < kWorkPerPoll) return false;
    pending_ = 0;
    stopped_ = request_();
    return stopped_;
  }
  bool stopped() const { return stopped_; }

 private:
  const std::function<bool()>& request_;
  size_t pending_ = 0;
  bool stopped_ = false;
};

// The root of `tree`, created (as an unknown inner node) when the tree is empty.
octomap::OcTreeNode* EnsureRoot(octomap::OcTree& tree, bool* created = nullptr);

// Deletes every descendant of `node` and its child array (OctoMap's deleteNodeChild frees one
// node only and keeps the array, which a node must not hold when it is deleted).
void DeleteDescendants(octomap::OcTree& tree, octomap::OcTreeNode* node);

// Sets every voxel of `keys` to `log_odds`, using the coarsest nodes that fit inside the range
// (a box aligned to a node stays one node). Known leaves partly inside are expanded first, so
// their outside part keeps its value. Inner occupancy is NOT updated: call
// updateInnerOccupancy() when done.
void FillKeyBox(octomap::OcTree& tree, const KeyBox& keys, float log_odds);

// The full-resolution node of `key`, created when unknown (*created = true) or split out of a
// coarser known leaf (*created = false, it then holds the leaf's value). Inner occupancy is NOT
// updated.
octomap::OcTreeNode* TouchVoxel(octomap::OcTree& tree, const octomap::OcTreeKey& key,
                                bool* created);

// Bounds of known space (the full extent of every leaf, pruned leaves included) as keys;
// Empty() for an empty tree. Branch and bound: subtrees already inside the bounds are skipped.
KeyBox KnownKeyBounds(const octomap::OcTree& tree);
Box KnownBounds(const octomap::OcTree& tree);

// One post-order pass doing what OctoMap's updateInnerOccupancy() then prune() do: every inner
// node takes the max log-odds of its children, and 8 leaf children of equal value collapse into
// their parent. OctoMap's prune() walks the whole tree once per depth level (up to 15 passes),
// which dominated the region query; one bottom-up pass reaches the same fixed point. The pass
// also recounts the tree's nodes.
void UpdateInnerAndPrune(octomap::OcTree& tree);

// MergeOctreeInto without its final UpdateInnerAndPrune (defined in octree_merge.cc), so that a
// caller fusing many trees into one finalises once. Resolutions must match.
// With `consume_src` (depth-aware only), source subtrees that meet unknown destination space
// are moved into dst instead of copied: src is left partly emptied and must only be destroyed.
// dst's node count is then stale until UpdateInnerAndPrune recounts it.
enum class MergeKind { kDepthAware, kFast };
void MergeNodesInto(const octomap::OcTree& src, octomap::OcTree& dst, MergeKind kind);
void MergeNodesIntoConsuming(octomap::OcTree& src, octomap::OcTree& dst);

// Depth-aware fusion (as MergeNodesInto) of only the part of src inside `keys`: subtrees of src
// that lie fully inside are fused (or copied into unknown dst space) whole at their depth; only
// nodes crossing a face of the box are descended, and a src leaf crossing a face is fused over
// exactly its inside volume, at the coarsest nodes that fit. Each dst node is created once.
// src stays untouched (it may be a shared, cached tree). Inner occupancy is NOT updated.
void MergeNodesInBox(const octomap::OcTree& src, octomap::OcTree& dst, const KeyBox& keys);

// Moves child `index` of `from` (with its subtree) to child `index` of `to`, which must not
// exist. Neither tree's node count is updated.
void MoveChild(octomap::OcTreeNode* from, octomap::OcTreeNode* to, unsigned int index);

// Copies the sensor model and clamping thresholds (everything but the resolution and nodes).
void CopyOccupancyParams(const octomap::OcTree& from, octomap::OcTree& to);

// ---- building a tree from voxels in tree order ----------------------------------------------
// Morton code of a key in OctoMap's child order: bits 3b, 3b + 1, 3b + 2 hold bit b of the x, y
// and z key, so the child index at depth d is (code >> 3 * (15 - d)) & 7 and ascending codes
// visit the voxels depth-first in child order.
inline uint64_t SpreadBits(uint64_t v) {
  v &= 0xffff;
  v = (v | (v << 16)) & 0x0000ff0000ffULL;
  v = (v | (v << 8)) & 0x00f00f00f00fULL;
  v = (v | (v << 4)) & 0x0c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x249249249249ULL;
  return v;
}
inline uint64_t MortonCode(int x, int y, int z) {
  return SpreadBits(static_cast<uint64_t>(x)) | (SpreadBits(static_cast<uint64_t>(y)) << 1) |
         (SpreadBits(static_cast<uint64_t>(z)) << 2);
}

struct MortonVoxel {
  uint64_t code;  // MortonCode of the voxel's key
  float log_odds;
};

// Sorts `voxels` by code and keeps, for each code, the highest log-odds (the fast transform's
// rule: a wall wins a voxel it shares with free space).
void SortKeepMax(std::vector<MortonVoxel>& voxels);

// Creates one full-resolution leaf per voxel in an EMPTY tree, each node exactly once (the path
// shared with the previous voxel is reused), instead of one root-to-leaf search per voxel.
// `voxels` must be sorted by code without duplicates. Inner occupancy is NOT updated and
// nothing is pruned: call UpdateInnerAndPrune() when done. With `stop`, gives up (leaving a
// partial tree) once it says so.
void BuildFromSortedVoxels(octomap::OcTree& tree, const std::vector<MortonVoxel>& voxels,
                           StopPoller* stop = nullptr);

// Deletes the root when it is a childless node (left behind by a merge that wrote nothing into a
// root it created), so that an empty result is an empty tree.
void DeleteBareRoot(octomap::OcTree& tree);

}  // namespace atlas::alignment::internal
