// A bounded worker pool on Boost.Asio's thread_pool. "Bounded" counts tasks queued or running:
// a caller first reserves a slot (TryReserve fails when the pool is full, which the gRPC layer
// reports as RESOURCE_EXHAUSTED), so callers never block on the pool.
//
// Thread safety: thread-safe.
#pragma once

#include <atomic>
#include <boost/asio/thread_pool.hpp>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string_view>

namespace atlas::server {

class WorkerPool {
 public:
  struct Params {
    int threads = 1;     // worker threads
    int capacity = 256;  // tasks queued or running at once
  };
  explicit WorkerPool(const Params& params);
  ~WorkerPool();  // Join()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Takes one slot; false when `capacity` tasks are already queued or running.
  bool TryReserve();
  // Gives back a reserved slot that will not be used.
  void CancelReservation();
  // Called on the worker with the message of an exception the task threw; must not throw.
  using ExceptionHandler = std::function<void(std::string_view what)>;

  // Runs `task` on a worker, using a slot taken by TryReserve.
  void SubmitReserved(std::function<void()> task, ExceptionHandler on_exception = {});
  // Runs `task` on a worker beyond the bound (start-up requeue of work already accepted).
  void SubmitUnbounded(std::function<void()> task, ExceptionHandler on_exception = {});

  // Waits until no task is queued or running, at most `timeout`. True when idle.
  bool WaitIdle(std::chrono::steady_clock::duration timeout);
  // Waits for every submitted task to finish and stops the threads. Idempotent.
  void Join();

  int threads() const { return params_.threads; }
  int capacity() const { return params_.capacity; }
  int in_flight() const;

 private:
  void Post(std::function<void()> task, ExceptionHandler on_exception);

  const Params params_;
  boost::asio::thread_pool pool_;
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  int in_flight_ = 0;
  bool joined_ = false;
};

}  // namespace atlas::server
