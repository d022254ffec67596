// Backup through a real in-process server on a real SQLite file: the streamed copy opens as an
// atlas holding what was stored, the server's temporary copy is gone once the call ends
// (finished or cancelled), and an atlas held in memory is refused.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "atlas/storage/atlas_db.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
const std::string kTidyup = std::string(ATLAS_TEST_DATA_DIR) + "/fr_078_tidyup.bt";
const std::string kCollege = std::string(ATLAS_TEST_DATA_DIR) + "/new_college.bt";

Fetched FetchBackup(v1::AtlasService::Stub& stub, v1::BackupInfo* info) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto reader = stub.Backup(&context, v1::BackupRequest());
  return DrainChunks(*reader, info);
}

// The server's temporary copies in `dir`.
std::vector<std::string> ServerCopiesIn(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".backup-") != std::string::npos) found.push_back(name);
  }
  return found;
}

class BackupTest : public ServerTest {
 protected:
  // Fills the database file, before the server starts, with `count` submap rows whose blobs are
  // `bytes` long (not octrees: a backup copies pages, it never decodes them).
  void FillDatabase(int count, size_t bytes) {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{config_.db});
    ASSERT_TRUE(db.ok()) << db.status();
    storage::SubmapRecord submap;
    submap.robot_id = "filler";
    submap.resolution = 0.05;
    submap.bounding_box.max = Eigen::Vector3d(1.0, 1.0, 1.0);
    for (int i = 0; i < count; ++i) {
      submap.submap_id = "fill" + std::to_string(i);
      const std::string blob(bytes, static_cast<char>('a' + i % 26));
      ASSERT_TRUE((*db)->InsertSubmapVersion(submap, blob, /*queue_job=*/false).ok());
    }
  }
  void UploadFile(const std::string& robot, const std::string& id, const std::string& path) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, Header(robot, id), ReadFileBytes(path), &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
};

TEST_F(BackupTest, TheStreamIsAnAtlasHoldingWhatWasStored) {
  StartServer();
  UploadFile("robot-a", "a", kGeb079);
  v1::BackupInfo info;
  const Fetched copy = FetchBackup(*stub_, &info);
  ASSERT_TRUE(copy.status.ok()) << copy.status.error_message();
  EXPECT_EQ(copy.bytes.size(), info.byte_size());
  EXPECT_EQ(info.schema_version(), static_cast<uint32_t>(storage::AtlasDb::kSchemaVersion));
  EXPECT_TRUE(ServerCopiesIn(dir_).empty());

  const std::string path = dir_ + "/restored.db";
  std::ofstream(path, std::ios::binary) << copy.bytes;
  auto restored = storage::AtlasDb::Open(storage::AtlasDb::Params{path});
  ASSERT_TRUE(restored.ok()) << restored.status();
  auto blob = (*restored)->GetSubmapBlob("a");
  ASSERT_TRUE(blob.ok()) << blob.status();
  EXPECT_EQ(*blob, ReadFileBytes(kGeb079));
}

TEST_F(BackupTest, ACancelledStreamLeavesNoCopyBehind) {
  StartServer();
  // More than one chunk, so that the copy is still being sent when the client goes.
  UploadFile("robot-a", "a", kGeb079);
  UploadFile("robot-b", "b", kTidyup);
  UploadFile("robot-c", "c", kCollege);
  grpc::ClientContext context;
  auto reader = stub_->Backup(&context, v1::BackupRequest());
  v1::BackupChunk message;
  ASSERT_TRUE(reader->Read(&message));
  ASSERT_TRUE(message.has_info());
  EXPECT_GT(message.info().byte_size(), kChunkBytes);
  context.TryCancel();
  while (reader->Read(&message)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The handler notices the cancel on its own thread; bounded wait for it to clean up.
  for (int i = 0; i < 300 && !ServerCopiesIn(dir_).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(ServerCopiesIn(dir_).empty());
  // The atlas itself is untouched and can be copied again.
  const Fetched again = FetchBackup(*stub_, nullptr);
  EXPECT_TRUE(again.status.ok()) << again.status.error_message();
}

// The copy steps 256 pages (1 MiB) at a time; a stop between two steps ends it there.
TEST_F(BackupTest, ACopyStoppedBetweenStepsEndsThereAndLeavesNothing) {
  FillDatabase(16, 256 * 1024);  // 4 MiB: several steps
  StartServer();
  int asked = 0;
  auto copy = server_->coordinator().Backup([&]() -> absl::Status {
    // 1: before the copy; 2: before its first step; 3: before its second.
    return ++asked < 3 ? absl::OkStatus() : absl::CancelledError("the client cancelled the call");
  });
  EXPECT_EQ(copy.status().code(), absl::StatusCode::kCancelled);
  EXPECT_NE(copy.status().message().find("cancelled after copying 256 of"), std::string::npos)
      << copy.status();
  EXPECT_EQ(asked, 3);
  EXPECT_TRUE(ServerCopiesIn(dir_).empty());
  // The atlas is untouched and copies whole afterwards.
  v1::BackupInfo info;
  const Fetched whole = FetchBackup(*stub_, &info);
  ASSERT_TRUE(whole.status.ok()) << whole.status.error_message();
  EXPECT_GT(info.byte_size(), 16u * 256 * 1024);
}

TEST_F(BackupTest, StopBackupsEndsARunningCopyAndRefusesNewOnes) {
  FillDatabase(16, 256 * 1024);
  StartServer();
  int asked = 0;
  auto copy = server_->coordinator().Backup([&] {
    // A shutdown beginning while the first step runs.
    if (++asked == 2) server_->coordinator().StopBackups();
    return absl::OkStatus();
  });
  EXPECT_EQ(copy.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(copy.status().message().find("cancelled after copying 256 of"), std::string::npos)
      << copy.status();
  EXPECT_NE(copy.status().message().find("shutting down"), std::string::npos);
  EXPECT_TRUE(ServerCopiesIn(dir_).empty());
  const Fetched refused = FetchBackup(*stub_, nullptr);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(refused.status.error_message().find("backup cancelled before it began"),
            std::string::npos)
      << refused.status.error_message();
}

TEST_F(BackupTest, StaleCopiesBesideTheDatabaseAreRemovedAtStartOthersKept) {
  std::filesystem::create_directories(dir_ + "/other");
  const std::vector<std::string> stale = {
      "atlas.db.backup-in-progress-3", "atlas.db.backup-in-progress-12.tmp",
      "atlas.db.backup-in-progress-12.tmp-journal", "atlas.db.backup-in-progress-4.tmp-wal"};
  const std::vector<std::string> kept = {
      "atlas.db.backup-1",                  // someone's own backup
      "atlas.db.backup-in-progress-",       // no number
      "atlas.db.backup-in-progress-7.old",  // not a name atlasd writes
      "atlas.db.backup-in-progress-x",
      "other.db.backup-in-progress-3",
      "other/atlas.db.backup-in-progress-3"};
  for (const auto& names : {stale, kept}) {
    for (const std::string& name : names) std::ofstream(dir_ + "/" + name) << "copy";
  }
  StartServer();
  for (const std::string& name : stale) EXPECT_FALSE(std::filesystem::exists(dir_ + "/" + name));
  for (const std::string& name : kept) EXPECT_TRUE(std::filesystem::exists(dir_ + "/" + name));
}

TEST_F(BackupTest, AnAtlasInMemoryIsRefused) {
  config_.db = ":memory:";
  StartServer();
  const Fetched copy = FetchBackup(*stub_, nullptr);
  EXPECT_EQ(copy.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
      << copy.status.error_message();
  EXPECT_NE(copy.status.error_message().find("memory"), std::string::npos);
}

}  // namespace
}  // namespace atlas::server::testing
