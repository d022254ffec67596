// A least-recently-used map bounded by the bytes its values hold (each value's size is given
// when it is stored). The server keeps decoded octrees and prepared maps in it; values are
// normally shared_ptr<const T> or handles to immutable data, so an evicted value stays alive
// while a caller still holds it.
//
// Thread safety: thread-safe (one mutex); values are copied out under the lock.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <utility>

namespace atlas::server {

template <typename Key, typename Value>
class ByteLru {
 public:
  explicit ByteLru(uint64_t capacity_bytes) : capacity_bytes_(capacity_bytes) {}

  // The value, now the most recently used; nullopt when absent.
  std::optional<Value> Get(const Key& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = index_.find(key);
    if (it == index_.end()) return std::nullopt;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->value;
  }

  // Stores the value (replacing the same key), evicting the least recently used entries until
  // it fits. A value larger than the capacity is not stored.
  void Put(const Key& key, Value value, uint64_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = index_.find(key); it != index_.end()) EraseLocked(it->second);
    if (bytes > capacity_bytes_) return;
    while (!lru_.empty() && bytes_ + bytes > capacity_bytes_) EraseLocked(std::prev(lru_.end()));
    lru_.push_front(Entry{key, std::move(value), bytes});
    index_[key] = lru_.begin();
    bytes_ += bytes;
  }

  // Removes every entry whose key satisfies `predicate`.
  void EraseIf(const std::function<bool(const Key&)>& predicate) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = lru_.begin(); it != lru_.end();) {
      const auto next = std::next(it);
      if (predicate(it->key)) EraseLocked(it);
      it = next;
    }
  }

  void Clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    lru_.clear();
    index_.clear();
    bytes_ = 0;
  }

  uint64_t bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return bytes_;
  }
  size_t entries() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lru_.size();
  }
  uint64_t capacity_bytes() const { return capacity_bytes_; }

 private:
  struct Entry {
    Key key;
    Value value;
    uint64_t bytes = 0;
  };
  using Iterator = typename std::list<Entry>::iterator;

  void EraseLocked(Iterator it) {
    bytes_ -= it->bytes;
    index_.erase(it->key);
    lru_.erase(it);
  }

  const uint64_t capacity_bytes_;
  mutable std::mutex mutex_;
  std::list<Entry> lru_;  // front = most recently used
  std::map<Key, Iterator> index_;
  uint64_t bytes_ = 0;
};

}  // namespace atlas::server
