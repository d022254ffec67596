// A cap on streams open at once (uploads, job watchers): a stream takes a slot when it starts
// and gives it back when it ends; beyond the cap it is refused instead of queued, so the
// memory and threads that open streams hold stay bounded by the configuration.
//
// Thread safety: thread-safe.
#pragma once

#include <atomic>

namespace atlas::server {

class StreamSlots {
 public:
  explicit StreamSlots(int max_open) : max_open_(max_open) {}
  // False (and nothing taken) when every slot is in use.
  bool TryTake() {
    if (open_.fetch_add(1) < max_open_) return true;
    open_.fetch_sub(1);
    return false;
  }
  void Give() { open_.fetch_sub(1); }
  int open() const { return open_.load(); }
  int max_open() const { return max_open_; }

 private:
  const int max_open_;
  std::atomic<int> open_{0};
};

}  // namespace atlas::server
