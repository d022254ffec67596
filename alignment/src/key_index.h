// Dense indices for 64-bit cell keys: the first key inserted gets 0, the next new one 1, and so
// on. One open-addressing table with linear probing, for the per-cell grouping done over millions
// of points while a map is prepared, where std::unordered_map spends most of its time allocating.
//
// Thread safety: Insert() is not thread safe; Find() may be called concurrently once filled.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace atlas::alignment {

class KeyIndex {
 public:
  // `expected_keys` only sizes the table up front; it grows as needed.
  explicit KeyIndex(size_t expected_keys = 0);
  // The key's index; a new key gets size() and *inserted is set (when not null).
  uint32_t Insert(uint64_t key, bool* inserted = nullptr);
  // The key's index, or -1 when it was never inserted.
  int64_t Find(uint64_t key) const;
  size_t size() const { return size_; }

 private:
  struct Slot {
    uint64_t key;
    uint32_t index;  // kFree when empty
  };
  static constexpr uint32_t kFree = ~uint32_t{0};

  void Grow();
  size_t Home(uint64_t key) const;

  std::vector<Slot> slots_;  // size a power of two, at most half full
  size_t mask_ = 0;
  size_t size_ = 0;
};

}  // namespace atlas::alignment
