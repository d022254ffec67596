// An in-memory LRU cache of decoded submap octrees, bounded by bytes, so that repeated region
// queries do not decode the same blobs again. Keyed by (submap id, version, variant): a new
// version is a new key, so a cached tree is never stale. The variant tells apart derived trees of
// one version (e.g. the submap already placed in a region frame); "" is the decoded submap.
//
// Thread safety: thread-safe (ByteLru's mutex). Trees are shared read-only (shared_ptr<const>), so
// an evicted tree stays alive while a query still uses it. Loading runs outside the lock.
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <tuple>

#include "absl/status/statusor.h"
#include "atlas/server/byte_lru.h"

namespace atlas::server {

class OctreeCache {
 public:
  struct Params {
    uint64_t capacity_bytes = 1ull << 30;  // bytes of decoded trees kept; 0 = keep nothing
  };
  using TreePtr = std::shared_ptr<const octomap::OcTree>;
  using Loader = std::function<absl::StatusOr<TreePtr>()>;

  explicit OctreeCache(const Params& params);

  // The cached tree, or nullptr.
  TreePtr Get(const std::string& submap_id, uint32_t version, const std::string& variant = "");
  // Stores the tree (replacing the same key), evicting the least recently used entries until it
  // fits. A tree larger than the capacity is not stored.
  void Put(const std::string& submap_id, uint32_t version, TreePtr tree, uint64_t bytes,
           const std::string& variant = "");
  // Get, or load + Put on a miss. Two threads missing the same key may both load (harmless).
  absl::StatusOr<TreePtr> GetOrLoad(const std::string& submap_id, uint32_t version,
                                    const Loader& load);
  void Erase(const std::string& submap_id);  // every version and variant
  void Clear();

  uint64_t bytes() const { return lru_.bytes(); }
  uint64_t capacity_bytes() const { return lru_.capacity_bytes(); }
  size_t entries() const { return lru_.entries(); }

  // What a decoded tree costs in memory (OctoMap's own estimate of its nodes).
  static uint64_t EstimateBytes(const octomap::OcTree& tree);

 private:
  using Key = std::tuple<std::string, uint32_t, std::string>;  // id, version, variant
  ByteLru<Key, TreePtr> lru_;
};

}  // namespace atlas::server
