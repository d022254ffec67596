#include "atlas/server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace atlas::server {
namespace {

TEST(WorkerPoolTest, BoundedByCapacity) {
  WorkerPool pool(WorkerPool::Params{1, 2});
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.TryReserve());
  pool.SubmitReserved([&] {
    gate.wait();
    ++ran;
  });
  ASSERT_TRUE(pool.TryReserve());
  pool.SubmitReserved([&] { ++ran; });
  EXPECT_FALSE(pool.TryReserve());  // two queued or running: full, no blocking
  EXPECT_EQ(pool.in_flight(), 2);
  release.set_value();
  EXPECT_TRUE(pool.WaitIdle(std::chrono::seconds(30)));
  EXPECT_EQ(ran.load(), 2);
  EXPECT_TRUE(pool.TryReserve());
  pool.CancelReservation();
  EXPECT_EQ(pool.in_flight(), 0);
}

TEST(WorkerPoolTest, UnboundedSubmitAndJoinRunEverything) {
  std::atomic<int> ran{0};
  {
    WorkerPool pool(WorkerPool::Params{2, 1});
    for (int i = 0; i < 5; ++i) pool.SubmitUnbounded([&] { ++ran; });
    pool.Join();
    EXPECT_FALSE(pool.TryReserve());  // joined: takes nothing more
  }
  EXPECT_EQ(ran.load(), 5);
}

TEST(WorkerPoolTest, AThrowingTaskIsHandedToItsHandlerAndThePoolGoesOn) {
  WorkerPool pool(WorkerPool::Params{1, 4});
  std::mutex mutex;
  std::vector<std::string> caught;
  auto record = [&](std::string_view what) {
    std::lock_guard<std::mutex> lock(mutex);
    caught.emplace_back(what);
  };
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.TryReserve());
  pool.SubmitReserved([] { throw std::runtime_error("pcl blew up"); }, record);
  pool.SubmitUnbounded([] { throw std::bad_alloc(); }, record);
  pool.SubmitUnbounded([] { throw 42; });  // no handler: swallowed, the worker survives
  ASSERT_TRUE(pool.TryReserve());
  pool.SubmitReserved([&] { ++ran; });
  ASSERT_TRUE(pool.WaitIdle(std::chrono::seconds(30)));
  EXPECT_EQ(ran.load(), 1);
  EXPECT_EQ(pool.in_flight(), 0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(caught.size(), 2u);
  EXPECT_EQ(caught[0], "pcl blew up");
  EXPECT_NE(caught[1].find("bad_alloc"), std::string::npos) << caught[1];
}

}  // namespace
}  // namespace atlas::server
