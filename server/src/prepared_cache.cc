#include "atlas/server/prepared_cache.h"

namespace atlas::server {

absl::StatusOr<alignment::PreparedMap> PreparedCache::GetOrPrepare(
    const storage::SubmapRecord& submap, const alignment::Aligner& aligner, const TreeLoader& load,
    const alignment::RunOptions& options) {
  const Key key{submap.submap_id, submap.version, aligner.params().method};
  if (std::optional<alignment::PreparedMap> cached = lru_.Get(key)) return *cached;
  absl::StatusOr<OctreeCache::TreePtr> tree = load();
  if (!tree.ok()) return tree.status();
  absl::StatusOr<alignment::PreparedMap> prepared = aligner.Prepare(**tree, options);
  if (!prepared.ok()) return prepared.status();
  lru_.Put(key, *prepared, prepared->SizeBytes());
  std::lock_guard<std::mutex> lock(signatures_mutex_);
  // Only the newest version of an id is ever a candidate: older signatures are dead weight.
  for (auto it = signatures_.begin(); it != signatures_.end();) {
    const bool older =
        std::get<0>(it->first) == submap.submap_id && std::get<1>(it->first) < submap.version;
    it = older ? signatures_.erase(it) : std::next(it);
  }
  signatures_[key] = prepared->signature();
  return prepared;
}

std::optional<alignment::MapSignature> PreparedCache::Signature(const std::string& submap_id,
                                                                uint32_t version,
                                                                const std::string& method) const {
  std::lock_guard<std::mutex> lock(signatures_mutex_);
  const auto it = signatures_.find(Key{submap_id, version, method});
  if (it == signatures_.end()) return std::nullopt;
  return it->second;
}

void PreparedCache::Erase(const std::string& submap_id) {
  lru_.EraseIf([&](const Key& key) { return std::get<0>(key) == submap_id; });
  std::lock_guard<std::mutex> lock(signatures_mutex_);
  for (auto it = signatures_.begin(); it != signatures_.end();) {
    it = std::get<0>(it->first) == submap_id ? signatures_.erase(it) : std::next(it);
  }
}

}  // namespace atlas::server
