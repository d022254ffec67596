#include "atlas/server/octree_cache.h"

namespace atlas::server {

OctreeCache::OctreeCache(const Params& params) : lru_(params.capacity_bytes) {}

OctreeCache::TreePtr OctreeCache::Get(const std::string& submap_id, uint32_t version,
                                      const std::string& variant) {
  return lru_.Get(Key{submap_id, version, variant}).value_or(nullptr);
}

void OctreeCache::Put(const std::string& submap_id, uint32_t version, TreePtr tree, uint64_t bytes,
                      const std::string& variant) {
  lru_.Put(Key{submap_id, version, variant}, std::move(tree), bytes);
}

absl::StatusOr<OctreeCache::TreePtr> OctreeCache::GetOrLoad(const std::string& submap_id,
                                                            uint32_t version, const Loader& load) {
  if (TreePtr cached = Get(submap_id, version)) return cached;
  absl::StatusOr<TreePtr> loaded = load();
  if (!loaded.ok()) return loaded.status();
  Put(submap_id, version, *loaded, EstimateBytes(**loaded));
  return loaded;
}

void OctreeCache::Erase(const std::string& submap_id) {
  lru_.EraseIf([&](const Key& key) { return std::get<0>(key) == submap_id; });
}

void OctreeCache::Clear() { lru_.Clear(); }

uint64_t OctreeCache::EstimateBytes(const octomap::OcTree& tree) {
  return static_cast<uint64_t>(tree.memoryUsage());
}

}  // namespace atlas::server
