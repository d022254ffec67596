// Hostile ids, caps on open streams and watchers, cancelled uploads and a delete racing an
// upload, through a real in-process server.
#include <dirent.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <future>

#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

// Threads of this process (the in-process server's and the test's).
int ThreadCount() {
  int count = 0;
  if (DIR* tasks = opendir("/proc/self/task")) {
    while (const dirent* entry = readdir(tasks)) count += entry->d_name[0] != '.';
    closedir(tasks);
  }
  return count;
}

class LimitsTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    octree_ = ReadFileBytes(kGeb079);
    ASSERT_GT(octree_.size(), 100000u);
  }
  grpc::Status UploadAs(const v1::UploadHeader& header, uint64_t* job_id = nullptr) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, octree_, &response);
    if (job_id != nullptr) *job_id = response.job_id();
    return status;
  }
  std::string octree_;
};

TEST_F(LimitsTest, ControlCharactersInIdsAreRefusedNamingTheField) {
  StartServer();
  ASSERT_TRUE(UploadAs(Header("robot", "good")).ok());
  const std::string nul("a\0b", 3), esc = "\x1b[31mred", cr = "line\r";
  for (const std::string& bad : {nul, esc, cr, std::string(1, '\0')}) {
    grpc::Status status = UploadAs(Header("robot", bad));
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("submap_id must not contain control characters"),
              std::string::npos)
        << status.error_message();
    status = UploadAs(Header(bad, "fine"));
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("robot_id"), std::string::npos);
    status = UploadAs(RelativeHeader("robot", "fine", bad, Eigen::Matrix4d::Identity()));
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("reference_submap_id"), std::string::npos);
    // The message shows the id escaped, never the raw bytes.
    for (const char c : status.error_message()) EXPECT_FALSE(c == '\0' || c == '\x1b');

    grpc::ClientContext delete_context;
    v1::DeleteSubmapRequest delete_request;
    delete_request.set_submap_id(bad);
    v1::DeleteSubmapResponse deleted;
    EXPECT_EQ(stub_->DeleteSubmap(&delete_context, delete_request, &deleted).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(FetchSubmap(*stub_, bad, nullptr).status.error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    v1::QueryRegionRequest region;
    region.mutable_box()->mutable_max()->set_x(1);
    region.set_reference_submap_id(bad);
    EXPECT_EQ(FetchRegion(*stub_, region, nullptr).status.error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    grpc::ClientContext list_context;
    v1::ListSubmapsRequest list_request;
    list_request.set_robot_id(bad);
    v1::ListSubmapsResponse listed;
    EXPECT_EQ(stub_->ListSubmaps(&list_context, list_request, &listed).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  const auto stored = List();
  ASSERT_EQ(stored.size(), 1u);  // nothing but the good one
  EXPECT_EQ(stored[0].submap_id(), "good");
}

TEST_F(LimitsTest, UploadStreamsBeyondTheCapAreRefused) {
  config_.max_concurrent_uploads = 1;
  StartServer();
  grpc::ClientContext context;
  v1::UploadSubmapResponse first_response;
  auto first = stub_->UploadSubmap(&context, &first_response);
  v1::UploadSubmapRequest message;
  *message.mutable_header() = Header("robot", "first");
  ASSERT_TRUE(first->Write(message));
  // The open stream holds the only slot (it reaches the server before a bounded wait ends).
  grpc::Status second = grpc::Status::OK;
  for (int i = 0; i < 200; ++i) {
    second = UploadAs(Header("robot", "second"));
    if (!second.ok()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(second.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(second.error_message().find("max_concurrent_uploads 1"), std::string::npos)
      << second.error_message();
  message.Clear();
  message.set_chunk(octree_);
  ASSERT_TRUE(first->Write(message));
  first->WritesDone();
  ASSERT_TRUE(first->Finish().ok());
  // The slot is free again.
  EXPECT_TRUE(UploadAs(Header("robot", "third")).ok());
  std::vector<std::string> ids;
  for (const auto& submap : List()) ids.push_back(submap.submap_id());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"first", "third"}));
}

TEST_F(LimitsTest, CancelledUploadStoresNothing) {
  StartServer();
  grpc::ClientContext context;
  v1::UploadSubmapResponse response;
  auto writer = stub_->UploadSubmap(&context, &response);
  v1::UploadSubmapRequest message;
  *message.mutable_header() = Header("robot", "cancelled");
  ASSERT_TRUE(writer->Write(message));
  message.Clear();
  message.set_chunk(octree_);  // every byte of a valid octree, but the stream is never closed
  ASSERT_TRUE(writer->Write(message));
  context.TryCancel();
  EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(List().empty());
  EXPECT_TRUE(UploadAs(Header("robot", "after")).ok());
  EXPECT_EQ(List().size(), 1u);
}

TEST_F(LimitsTest, UploadBeyondTheStoredTotalIsRefusedAndStoresNothing) {
  const uint64_t size = octree_.size();
  config_.max_total_bytes = 2 * size + size / 2;
  StartServer();
  ASSERT_TRUE(UploadAs(Header("robot", "a")).ok());
  // An older version stays stored, so it counts.
  ASSERT_TRUE(UploadAs(Header("robot", "a")).ok());
  grpc::Status status = UploadAs(Header("robot", "b"));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const std::string& message = status.error_message();
  EXPECT_NE(message.find("total " + std::to_string(2 * size) + " bytes"), std::string::npos)
      << message;
  EXPECT_NE(message.find("upload of " + std::to_string(size) + " bytes"), std::string::npos)
      << message;
  EXPECT_NE(message.find("max_total_bytes (" + std::to_string(config_.max_total_bytes) + ")"),
            std::string::npos)
      << message;
  // A new version of a stored submap needs room too.
  EXPECT_EQ(UploadAs(Header("robot", "a")).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const auto stored = List();
  ASSERT_EQ(stored.size(), 1u);
  EXPECT_EQ(stored[0].submap_id(), "a");
  EXPECT_EQ(stored[0].version(), 2u);
  EXPECT_EQ(FetchSubmap(*stub_, "b", nullptr).status.error_code(), grpc::StatusCode::NOT_FOUND);

  // Deleting makes room again.
  grpc::ClientContext context;
  v1::DeleteSubmapRequest request;
  request.set_submap_id("a");
  v1::DeleteSubmapResponse deleted;
  ASSERT_TRUE(stub_->DeleteSubmap(&context, request, &deleted).ok());
  EXPECT_TRUE(UploadAs(Header("robot", "b")).ok());
}

TEST_F(LimitsTest, DeleteRacingARelativeUploadEitherRefusesOrPrecedesIt) {
  StartServer();
  int refused = 0, stored = 0;
  for (int round = 0; round < 6; ++round) {
    const std::string reference = "ref" + std::to_string(round);
    const std::string child = "child" + std::to_string(round);
    ASSERT_TRUE(UploadAs(Header("robot", reference)).ok());
    std::future<grpc::Status> upload = std::async(std::launch::async, [&] {
      return UploadAs(RelativeHeader("robot", child, reference, Eigen::Matrix4d::Identity()));
    });
    grpc::ClientContext context;
    v1::DeleteSubmapRequest request;
    request.set_submap_id(reference);
    v1::DeleteSubmapResponse deleted;
    ASSERT_TRUE(stub_->DeleteSubmap(&context, request, &deleted).ok());
    const grpc::Status status = upload.get();
    bool child_stored = false;
    for (const auto& submap : List()) child_stored |= submap.submap_id() == child;
    if (status.ok()) {
      ++stored;
      EXPECT_TRUE(child_stored);
    } else {
      ++refused;
      EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND) << status.error_message();
      EXPECT_FALSE(child_stored);
    }
  }
  EXPECT_EQ(refused + stored, 6);
}

TEST_F(LimitsTest, ManyWatchersSeeEveryTransitionWithoutAThreadEach) {
  constexpr int kWatchers = 32;
  config_.max_watchers = kWatchers;
  StartServer();
  uint64_t first_job = 0;
  ASSERT_TRUE(UploadAs(Header("robot", "first"), &first_job).ok());
  WaitForJob(*stub_, first_job);

  const int threads_before = ThreadCount();
  struct Watcher {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader;
  };
  std::vector<std::unique_ptr<Watcher>> watchers;
  for (int i = 0; i < kWatchers; ++i) {
    watchers.push_back(std::make_unique<Watcher>());
    Watcher& watcher = *watchers.back();
    watcher.context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    watcher.reader = stub_->WatchJobs(&watcher.context, v1::WatchJobsRequest());
    v1::Job job;
    ASSERT_TRUE(watcher.reader->Read(&job));  // the first job, from the snapshot: it is open
    EXPECT_EQ(job.job_id(), first_job);
  }
  // A synchronous server would hold one thread per open watcher.
  EXPECT_LT(ThreadCount() - threads_before, kWatchers / 2);

  // One more than the cap is refused.
  {
    grpc::ClientContext context;
    auto extra = stub_->WatchJobs(&context, v1::WatchJobsRequest());
    v1::Job job;
    while (extra->Read(&job)) {
    }
    const grpc::Status status = extra->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(status.error_message().find("max_watchers 32"), std::string::npos);
  }

  uint64_t job_id = 0;
  ASSERT_TRUE(UploadAs(Header("robot", "second"), &job_id).ok());
  for (auto& watcher : watchers) {
    std::vector<v1::JobState> states;
    v1::Job job;
    while (watcher->reader->Read(&job)) {
      if (job.job_id() != job_id) continue;
      states.push_back(job.state());
      if (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED) break;
    }
    ASSERT_FALSE(states.empty());
    EXPECT_EQ(states.front(), v1::JOB_STATE_QUEUED);
    EXPECT_EQ(states.back(), v1::JOB_STATE_DONE);
    EXPECT_GE(states.size(), 3u);  // queued, running (each stage), done
    watcher->context.TryCancel();
  }
}

}  // namespace
}  // namespace atlas::server::testing
