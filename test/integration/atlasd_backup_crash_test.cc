// A real atlasd killed (SIGKILL) while it sends a backup leaves its temporary copy beside the
// database; the next start removes it, and nothing else. SIGTERM during a backup the client has
// stopped reading ends the call within the grace, and the copy goes with it.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "atlas/storage/atlas_db.h"
#include "atlas/v1/atlas.grpc.pb.h"
#include "atlasd_process.h"

namespace atlas::integration {
namespace {

namespace fs = std::filesystem;
constexpr auto kWait = std::chrono::seconds(30);

class AtlasdBackupCrashTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "atlasd_backup_crash_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    db_ = dir_ + "/atlas.db";
  }
  void TearDown() override {
    if (atlasd_.pid > 0) StopAtlasd(atlasd_, SIGKILL, std::chrono::seconds(10));
    std::error_code ignored;
    if (!HasFailure()) fs::remove_all(dir_, ignored);
  }

  // 48 MiB of submap rows, written before atlasd starts: far more than a stream's flow-control
  // window, so a backup the client stops reading stays on the server, mid-stream. The blobs are
  // not octrees; a backup copies pages and never decodes them.
  void FillDatabase() {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{db_});
    ASSERT_TRUE(db.ok()) << db.status();
    storage::SubmapRecord submap;
    submap.robot_id = "filler";
    submap.resolution = 0.05;
    submap.bounding_box.max = Eigen::Vector3d(1.0, 1.0, 1.0);
    for (int i = 0; i < 48; ++i) {
      submap.submap_id = "fill" + std::to_string(i);
      const std::string blob(1u << 20, static_cast<char>('a' + i % 26));
      ASSERT_TRUE((*db)->InsertSubmapVersion(submap, blob, /*queue_job=*/false).ok());
    }
  }

  void Start(const std::string& name) {
    atlasd_ = SpawnAtlasd(
        ATLASD_PATH,
        {"--db", db_, "--listen", "127.0.0.1:0", "--workers", "1", "--shutdown-grace-seconds", "1"},
        dir_ + "/" + name, kWait);
    ASSERT_FALSE(atlasd_.address.empty()) << ReadWholeFile(atlasd_.stderr_path);
    stub_ = v1::AtlasService::NewStub(
        grpc::CreateChannel(atlasd_.address, grpc::InsecureChannelCredentials()));
  }

  // A backup call whose client reads the info message and then stops reading.
  struct StalledBackup {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<v1::BackupChunk>> reader;
    v1::BackupChunk first;
  };
  void StartStalledBackup(StalledBackup* backup) {
    backup->context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    backup->reader = stub_->Backup(&backup->context, v1::BackupRequest());
    ASSERT_TRUE(backup->reader->Read(&backup->first));
    ASSERT_TRUE(backup->first.has_info());
    ASSERT_GT(backup->first.info().byte_size(), 48u << 20);
  }

  bool Exists(const std::string& name) const { return fs::exists(dir_ + "/" + name); }

  std::string dir_;
  std::string db_;
  AtlasdProcess atlasd_;
  std::unique_ptr<v1::AtlasService::Stub> stub_;
};

TEST_F(AtlasdBackupCrashTest, KilledMidBackupItsCopyIsRemovedAtTheNextStartAndNothingElse) {
  FillDatabase();
  // A backup someone made beside the database, under a name of their own: never touched.
  fs::copy_file(db_, dir_ + "/atlas.db.backup-1");
  std::ofstream(dir_ + "/atlas.db.backup-in-progress-9.tmp") << "left by an older crash";
  Start("first");
  {
    StalledBackup stalled;
    StartStalledBackup(&stalled);
    ASSERT_TRUE(Exists("atlas.db.backup-in-progress-1"));
    const std::optional<int> killed = StopAtlasd(atlasd_, SIGKILL, kWait);
    ASSERT_TRUE(killed.has_value() && WIFSIGNALED(*killed));
  }
  EXPECT_TRUE(Exists("atlas.db.backup-in-progress-1"));  // what the crash left

  Start("second");
  EXPECT_FALSE(Exists("atlas.db.backup-in-progress-1"));
  EXPECT_FALSE(Exists("atlas.db.backup-in-progress-9.tmp"));
  EXPECT_TRUE(Exists("atlas.db.backup-1"));
  const std::string log = ReadWholeFile(atlasd_.stderr_path);
  EXPECT_NE(log.find("event=stale_backup_copy_removed"), std::string::npos) << log;
  {
    auto kept = storage::AtlasDb::Open(storage::AtlasDb::Params{dir_ + "/atlas.db.backup-1"});
    ASSERT_TRUE(kept.ok()) << kept.status();
    auto submaps = (*kept)->ListLatestSubmaps();
    ASSERT_TRUE(submaps.ok());
    EXPECT_EQ(submaps->size(), 48u);
  }

  // SIGTERM with a stalled backup: the call ends within the grace and its copy is removed.
  {
    StalledBackup stalled;
    StartStalledBackup(&stalled);
    ASSERT_TRUE(Exists("atlas.db.backup-in-progress-1"));
    const std::optional<int> stopped = StopAtlasd(atlasd_, SIGTERM, kWait);
    ASSERT_TRUE(stopped.has_value());
    EXPECT_TRUE(WIFEXITED(*stopped) && WEXITSTATUS(*stopped) == 0) << *stopped;
  }
  EXPECT_FALSE(Exists("atlas.db.backup-in-progress-1"));
}

}  // namespace
}  // namespace atlas::integration
