// Prepared maps (alignment::PreparedMap) of submap versions in a byte-bounded LRU keyed by
// (submap id, version, method), beside the decoded-octree cache: a submap version is prepared
// once and then aligned against many uploads. The signatures of the versions prepared since
// start-up are kept apart (they are small and outlive an evicted map), so candidates can be
// ranked without preparing them again.
//
// Thread safety: thread-safe. Two threads missing the same key may both prepare (harmless).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "absl/status/statusor.h"
#include "atlas/alignment/aligner.h"
#include "atlas/server/byte_lru.h"
#include "atlas/server/octree_cache.h"
#include "atlas/storage/records.h"

namespace atlas::server {

class PreparedCache {
 public:
  struct Params {
    uint64_t capacity_bytes = 512ull << 20;  // bytes of prepared maps kept; 0 = keep none
  };
  using TreeLoader = std::function<absl::StatusOr<OctreeCache::TreePtr>()>;

  explicit PreparedCache(const Params& params) : lru_(params.capacity_bytes) {}

  // The cached prepared map of the version, or one prepared now from the tree `load` gives.
  absl::StatusOr<alignment::PreparedMap> GetOrPrepare(const storage::SubmapRecord& submap,
                                                      const alignment::Aligner& aligner,
                                                      const TreeLoader& load,
                                                      const alignment::RunOptions& options);
  // The signature of a version prepared since start-up for `method`, if any.
  std::optional<alignment::MapSignature> Signature(const std::string& submap_id, uint32_t version,
                                                   const std::string& method) const;
  void Erase(const std::string& submap_id);  // every version and method

  uint64_t bytes() const { return lru_.bytes(); }
  size_t entries() const { return lru_.entries(); }

 private:
  using Key = std::tuple<std::string, uint32_t, std::string>;  // id, version, method
  ByteLru<Key, alignment::PreparedMap> lru_;
  mutable std::mutex signatures_mutex_;
  std::map<Key, alignment::MapSignature> signatures_;
};

}  // namespace atlas::server
