#include "atlas/server/job_events.h"

namespace atlas::server {

void JobEvents::Publish(const storage::JobRecord& job) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [subscription, subscriber] : subscribers_) subscriber->OnJobChanged(job);
}

uint64_t JobEvents::Subscribe(Subscriber* subscriber) {
  std::lock_guard<std::mutex> lock(mutex_);
  const uint64_t subscription = next_subscription_++;
  if (closed_) {
    subscriber->OnEventsClosed();
  } else {
    subscribers_.emplace(subscription, subscriber);
  }
  return subscription;
}

void JobEvents::Unsubscribe(uint64_t subscription) {
  std::lock_guard<std::mutex> lock(mutex_);
  subscribers_.erase(subscription);
}

void JobEvents::Close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return;
  closed_ = true;
  for (const auto& [subscription, subscriber] : subscribers_) subscriber->OnEventsClosed();
  subscribers_.clear();
}

}  // namespace atlas::server
