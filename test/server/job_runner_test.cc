// JobRunner on a real database file and the real aligner, without the gRPC layer: a task that
// throws ends its job failed (through the worker pool's guard, wired as the coordinator wires
// it) and the runner goes on with the next job.
#include "atlas/server/job_runner.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>

#include "atlas/alignment/octree_codec.h"
#include "atlas/server/worker_pool.h"

namespace atlas::server {
namespace {

class JobRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("atlas_job_runner_test_" + std::to_string(::getpid()) + ".db"))
                .string();
    std::filesystem::remove(path_);
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{path_});
    ASSERT_TRUE(db.ok()) << db.status();
    db_ = std::make_unique<LockedDb>(std::move(*db));
    auto aligner = alignment::Aligner::Create(alignment::AlignerParams{});
    ASSERT_TRUE(aligner.ok()) << aligner.status();
    aligner_ = std::make_unique<alignment::Aligner>(std::move(*aligner));
    logger_ =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    runner_ = std::make_unique<JobRunner>(
        JobServices{*db_, trees_, prepared_, view_, events_, *aligner_, cancel_, logger_, {}, ""},
        stopping_);
  }
  void TearDown() override {
    runner_.reset();
    db_.reset();
    std::filesystem::remove(path_);
  }
  storage::JobRecord Insert(const std::string& id) {
    const std::string bytes = [] {
      std::ifstream in(std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt", std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    }();
    storage::SubmapRecord submap;
    submap.submap_id = id;
    submap.robot_id = "r";
    submap.resolution = 0.08;
    auto inserted = db_->With([&](storage::AtlasDb& db) {
      auto stored = db.InsertSubmapVersion(submap, bytes, true);
      if (stored.ok()) {
        EXPECT_TRUE(view_.Refresh(db).ok());
      }
      return stored;
    });
    EXPECT_TRUE(inserted.ok()) << inserted.status();
    return inserted.ok() ? inserted->job : storage::JobRecord{};
  }
  storage::JobRecord Stored(uint64_t job_id) {
    auto job = db_->With([&](storage::AtlasDb& db) { return db.GetJob(job_id); });
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : storage::JobRecord{};
  }

  std::string path_;
  std::unique_ptr<LockedDb> db_;
  OctreeCache trees_{OctreeCache::Params{}};
  PreparedCache prepared_{PreparedCache::Params{}};
  AtlasView view_;
  JobEvents events_;
  std::unique_ptr<alignment::Aligner> aligner_;
  alignment::CancelToken cancel_;
  std::atomic<bool> stopping_{false};
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<JobRunner> runner_;
};

TEST_F(JobRunnerTest, AThrowingJobEndsFailedWithTheReasonAndTheNextJobRuns) {
  const storage::JobRecord broken = Insert("broken");
  const storage::JobRecord fine = Insert("fine");
  WorkerPool pool(WorkerPool::Params{1, 4});
  auto fail = [&](uint64_t job_id) {
    return [&, job_id](std::string_view what) { runner_->FailUnexpected(job_id, what); };
  };
  // Stands in for a job whose alignment runs out of memory.
  pool.SubmitUnbounded([] { throw std::bad_alloc(); }, fail(broken.job_id));
  pool.SubmitUnbounded([&] { runner_->Run(fine.job_id); }, fail(fine.job_id));
  ASSERT_TRUE(pool.WaitIdle(std::chrono::seconds(300)));

  const storage::JobRecord failed = Stored(broken.job_id);
  EXPECT_EQ(failed.state, storage::JobState::kFailed);
  EXPECT_NE(failed.reason.find("internal error: "), std::string::npos) << failed.reason;
  EXPECT_NE(failed.reason.find("bad_alloc"), std::string::npos) << failed.reason;
  const storage::JobRecord done = Stored(fine.job_id);
  EXPECT_EQ(done.state, storage::JobState::kDone) << done.reason;
  EXPECT_NE(done.reason.find("full search: "), std::string::npos) << done.reason;
}

TEST_F(JobRunnerTest, AJobOfAnOlderVersionIsSupersededAndAStoppingRunnerLeavesJobsQueued) {
  const storage::JobRecord first = Insert("a");
  const storage::JobRecord second = Insert("a");  // version 2
  runner_->Run(first.job_id);
  EXPECT_EQ(Stored(first.job_id).state, storage::JobState::kDone);
  EXPECT_EQ(Stored(first.job_id).reason, "superseded by version 2");
  stopping_ = true;
  runner_->Run(second.job_id);
  EXPECT_EQ(Stored(second.job_id).state, storage::JobState::kQueued);
}

}  // namespace
}  // namespace atlas::server
