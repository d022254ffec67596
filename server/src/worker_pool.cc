#include "atlas/server/worker_pool.h"

#include <boost/asio/post.hpp>
#include <cassert>
#include <exception>

namespace atlas::server {

WorkerPool::WorkerPool(const Params& params)
    : params_(params), pool_(static_cast<std::size_t>(params.threads > 0 ? params.threads : 1)) {
  assert(params.capacity > 0);
}

WorkerPool::~WorkerPool() { Join(); }

bool WorkerPool::TryReserve() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (joined_ || in_flight_ >= params_.capacity) return false;
  ++in_flight_;
  return true;
}

void WorkerPool::CancelReservation() {
  std::lock_guard<std::mutex> lock(mutex_);
  --in_flight_;
  if (in_flight_ == 0) idle_.notify_all();
}

namespace {

// Runs the task; an exception (bad_alloc, a library's own) goes to the handler, never further.
void RunGuarded(const std::function<void()>& task, const WorkerPool::ExceptionHandler& handler) {
  try {
    task();
  } catch (const std::exception& e) {
    if (handler) handler(e.what());
  } catch (...) {
    if (handler) handler("unknown exception");
  }
}

}  // namespace

void WorkerPool::Post(std::function<void()> task, ExceptionHandler on_exception) {
  boost::asio::post(pool_,
                    [this, task = std::move(task), on_exception = std::move(on_exception)]() {
                      RunGuarded(task, on_exception);
                      std::lock_guard<std::mutex> lock(mutex_);
                      --in_flight_;
                      if (in_flight_ == 0) idle_.notify_all();
                    });
}

void WorkerPool::SubmitReserved(std::function<void()> task, ExceptionHandler on_exception) {
  Post(std::move(task), std::move(on_exception));
}

void WorkerPool::SubmitUnbounded(std::function<void()> task, ExceptionHandler on_exception) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++in_flight_;
  }
  Post(std::move(task), std::move(on_exception));
}

bool WorkerPool::WaitIdle(std::chrono::steady_clock::duration timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, timeout, [this] { return in_flight_ == 0; });
}

void WorkerPool::Join() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (joined_) return;
    joined_ = true;
  }
  pool_.join();
}

int WorkerPool::in_flight() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return in_flight_;
}

}  // namespace atlas::server
