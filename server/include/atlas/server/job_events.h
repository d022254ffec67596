// Fan-out of job changes to WatchJobs streams: a subscriber is told of every change published
// after it subscribed, in order, and once when the events close (server shutdown).
//
// Thread safety: thread-safe. Subscribers are called on the publishing thread with the events'
// lock held, so they must be quick and must not call back into JobEvents; once Unsubscribe()
// returns, the subscriber is not called again.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>

#include "atlas/storage/records.h"

namespace atlas::server {

class JobEvents {
 public:
  class Subscriber {
   public:
    virtual ~Subscriber() = default;
    virtual void OnJobChanged(const storage::JobRecord& job) = 0;
    virtual void OnEventsClosed() = 0;  // nothing more will come
  };

  void Publish(const storage::JobRecord& job);
  // Returns the id to unsubscribe with. When the events are closed already, the subscriber is
  // told so at once (before this returns) and not kept.
  uint64_t Subscribe(Subscriber* subscriber);
  void Unsubscribe(uint64_t subscription);
  // Tells every subscriber that nothing more will come (server shutdown).
  void Close();

 private:
  std::mutex mutex_;
  std::map<uint64_t, Subscriber*> subscribers_;
  uint64_t next_subscription_ = 1;
  bool closed_ = false;
};

}  // namespace atlas::server
