#include "key_index.h"

namespace atlas::alignment {
namespace {

// Spreads the packed cell bits over the whole word (splitmix64 finaliser): packed keys of
// neighbouring cells differ only in low bits of each axis field.
uint64_t Mix(uint64_t k) {
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

size_t CapacityFor(size_t keys) {
  size_t capacity = 16;
  while (capacity < 2 * keys) capacity *= 2;
  return capacity;
}

}  // namespace

KeyIndex::KeyIndex(size_t expected_keys)
    : slots_(CapacityFor(expected_keys), Slot{0, kFree}), mask_(slots_.size() - 1) {}

size_t KeyIndex::Home(uint64_t key) const { return Mix(key) & mask_; }

uint32_t KeyIndex::Insert(uint64_t key, bool* inserted) {
  if (2 * (size_ + 1) > slots_.size()) Grow();
  size_t s = Home(key);
  for (; slots_[s].index != kFree; s = (s + 1) & mask_) {
    if (slots_[s].key == key) {
      if (inserted != nullptr) *inserted = false;
      return slots_[s].index;
    }
  }
  slots_[s] = Slot{key, static_cast<uint32_t>(size_++)};
  if (inserted != nullptr) *inserted = true;
  return slots_[s].index;
}

int64_t KeyIndex::Find(uint64_t key) const {
  for (size_t s = Home(key);; s = (s + 1) & mask_) {
    const Slot& slot = slots_[s];
    if (slot.index == kFree) return -1;
    if (slot.key == key) return slot.index;
  }
}

void KeyIndex::Grow() {
  std::vector<Slot> old(2 * slots_.size(), Slot{0, kFree});
  old.swap(slots_);
  mask_ = slots_.size() - 1;
  for (const Slot& slot : old) {
    if (slot.index == kFree) continue;
    size_t s = Home(slot.key);
    while (slots_[s].index != kFree) s = (s + 1) & mask_;
    slots_[s] = slot;
  }
}

}  // namespace atlas::alignment
