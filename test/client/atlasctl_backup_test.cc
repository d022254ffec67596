// `atlasctl backup PATH` against a real atlasd with auth on: an online copy taken while another
// upload runs, restored the documented way (the copy as the database of a fresh atlasd, no -wal
// or -shm beside it), and compared with what was stored before the copy: the same submap bytes,
// edges and graph. A robot token is refused, a PATH that cannot be written loses nothing, and the
// partial copies of killed runs are removed by the next backup to the same PATH.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "atlasctl_fixture.h"
#include "auth_daemon.h"
#include "process_runner.h"

namespace atlas::client {
namespace {

namespace fs = std::filesystem;
using testing::AuthConfig;
using testing::CtlAt;
using testing::Daemon;
using testing::MadeToken;
using testing::ProcessResult;
using testing::ReadWholeFile;
using testing::TokenNew;

const std::string kDataDir = ATLAS_TEST_DATA_DIR;
constexpr const char* kTransform = "0 -1 0 5  1 0 0 0  0 0 1 0.5  0 0 0 1";

nlohmann::json FindById(const nlohmann::json& items, const nlohmann::json& id) {
  for (const auto& item : items) {
    if (item.at("id") == id) return item;
  }
  return nlohmann::json();
}

class AtlasctlBackupTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("atlasctl_backup_");
    robot_ = TokenNew({"--robot", "r1"});
    admin_ = TokenNew({"--role", "admin", "--name", "ops"});
    fs::create_directories(dir_ + "/live");
    fs::create_directories(dir_ + "/restored");
  }
  void TearDown() override { testing::RemoveTree(dir_); }

  ProcessResult As(const MadeToken& who, const std::string& address,
                   std::vector<std::string> args) {
    args.insert(args.begin(), {"--token", who.token});
    return CtlAt(address, args);
  }
  nlohmann::json JsonOf(const std::string& address, const std::vector<std::string>& args) {
    const ProcessResult r = As(admin_, address, args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  }
  std::string Download(const std::string& address, const std::string& submap_id) {
    const std::string out = dir_ + "/" + submap_id + ".got";
    const ProcessResult r = As(admin_, address, {"get", submap_id, "-o", out});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadWholeFile(out);
  }
  // Files in `dir` whose names contain `part`.
  static std::vector<std::string> FilesWith(const std::string& dir, const std::string& part) {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.find(part) != std::string::npos) found.push_back(name);
    }
    return found;
  }

  std::string dir_;
  MadeToken robot_;
  MadeToken admin_;
};

TEST_F(AtlasctlBackupTest, OnlineCopyDuringAnUploadRestoresTheSameAtlas) {
  const Daemon live(dir_ + "/live", AuthConfig({robot_, admin_}));
  ASSERT_FALSE(live.address().empty()) << live.Errors();
  const std::string& at = live.address();
  ProcessResult r =
      As(robot_, at, {"upload", "--robot", "r1", "--id", "a", kDataDir + "/geb079.bt"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = As(admin_, at, {"upload", "--robot", "r2", "--id", "b", kDataDir + "/fr_078_tidyup.bt"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = As(admin_, at, {"jobs", "--wait", "--timeout", "600"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = As(admin_, at, {"link", "a", "b", "--transform", kTransform});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = As(admin_, at, {"anchor", "a"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json edges_before = JsonOf(at, {"edge", "list", "--json"}).at("edges");
  const nlohmann::json graph_before = JsonOf(at, {"graph", "--format", "json"});
  ASSERT_FALSE(edges_before.empty());

  // The copy is taken while another robot's upload streams in.
  ProcessResult concurrent;
  std::thread uploader([&] {
    concurrent =
        As(robot_, at, {"upload", "--robot", "r1", "--id", "c", kDataDir + "/new_college.bt"});
  });
  const std::string backup = dir_ + "/atlas.backup";
  const ProcessResult made = As(admin_, at, {"backup", backup});
  uploader.join();
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_EQ(concurrent.exit_code, 0) << concurrent.err;
  ASSERT_TRUE(fs::exists(backup));
  EXPECT_EQ(made.out, "backup: " + std::to_string(fs::file_size(backup)) + " bytes written to " +
                          backup + "\n");
  EXPECT_TRUE(FilesWith(dir_ + "/live", ".backup-").empty()) << "the server's copy was kept";
  EXPECT_TRUE(FilesWith(dir_, ".tmp-").empty()) << "the client's temporary file was kept";

  // Restore: the copy becomes the database of a stopped (here: new) atlasd.
  fs::copy_file(backup, dir_ + "/restored/atlas.db");
  const Daemon restored(dir_ + "/restored", AuthConfig({robot_, admin_}));
  ASSERT_FALSE(restored.address().empty()) << restored.Errors();
  const std::string& again = restored.address();
  EXPECT_EQ(Download(again, "a"), ReadWholeFile(kDataDir + "/geb079.bt"));
  EXPECT_EQ(Download(again, "b"), ReadWholeFile(kDataDir + "/fr_078_tidyup.bt"));
  const nlohmann::json listed = JsonOf(again, {"list", "--json"});
  for (const auto& submap : listed.at("submaps")) {
    if (submap.at("id") != "c") continue;
    // Either the whole upload or none of it made it into the copy.
    EXPECT_EQ(Download(again, "c"), ReadWholeFile(kDataDir + "/new_college.bt"));
  }
  const nlohmann::json edges_after = JsonOf(again, {"edge", "list", "--json"}).at("edges");
  for (const auto& edge : edges_before) {
    EXPECT_EQ(FindById(edges_after, edge.at("id")), edge) << edge.dump();
  }
  const nlohmann::json graph_after = JsonOf(again, {"graph", "--format", "json"});
  for (const char* id : {"a", "b"}) {
    const nlohmann::json before = FindById(graph_before.at("nodes"), id);
    const nlohmann::json after = FindById(graph_after.at("nodes"), id);
    ASSERT_TRUE(after.is_object()) << id;
    EXPECT_EQ(after.at("component"), before.at("component")) << id;
    EXPECT_LT((MatrixOf(after.at("pose")) - MatrixOf(before.at("pose"))).norm(), 1e-9) << id;
  }
  EXPECT_EQ(FindById(graph_after.at("nodes"), "b").at("component"), "a");
}

TEST_F(AtlasctlBackupTest, RobotTokensAndUnwritablePathsWriteNothing) {
  const Daemon live(dir_ + "/live", AuthConfig({robot_, admin_}));
  ASSERT_FALSE(live.address().empty()) << live.Errors();
  const std::string& at = live.address();

  const std::string refused_path = dir_ + "/robot.backup";
  const ProcessResult refused = As(robot_, at, {"backup", refused_path});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err.rfind("atlasctl: backup: PERMISSION_DENIED", 0), 0u) << refused.err;
  EXPECT_FALSE(fs::exists(refused_path));

  const std::string missing = dir_ + "/no-such-dir/atlas.backup";
  const ProcessResult lost = As(admin_, at, {"backup", missing});
  EXPECT_EQ(lost.exit_code, 1);
  EXPECT_EQ(testing::Lines(lost.err).size(), 1u) << lost.err;
  EXPECT_NE(lost.err.find("NOT_FOUND"), std::string::npos) << lost.err;
  EXPECT_NE(lost.err.find("directory '" + dir_ + "/no-such-dir' does not exist"), std::string::npos)
      << lost.err;
  EXPECT_FALSE(fs::exists(dir_ + "/no-such-dir"));
  EXPECT_TRUE(FilesWith(dir_ + "/live", ".backup-").empty());
  EXPECT_TRUE(FilesWith(dir_, ".tmp-").empty());
}

TEST_F(AtlasctlBackupTest, PartialCopiesOfKilledRunsAreRemovedByTheNextBackup) {
  const Daemon live(dir_ + "/live", AuthConfig({robot_, admin_}));
  ASSERT_FALSE(live.address().empty()) << live.Errors();
  // The id of a process that has exited and been reaped: a killed atlasctl.
  const pid_t gone = fork();
  ASSERT_GE(gone, 0);
  if (gone == 0) _exit(0);
  ASSERT_EQ(waitpid(gone, nullptr, 0), gone);
  const std::string backup = dir_ + "/atlas.backup";
  const std::string stale = backup + ".tmp-" + std::to_string(gone);
  // A copy still being written by a process that runs (this test), and names not of that form.
  const std::vector<std::string> kept = {
      backup + ".tmp-" + std::to_string(getpid()), backup + ".tmp-x",
      dir_ + "/other.backup.tmp-" + std::to_string(gone), dir_ + "/atlas.backup.old"};
  for (const std::string& path : kept) std::ofstream(path) << "partial";
  std::ofstream(stale) << "partial";

  const ProcessResult made = As(admin_, live.address(), {"backup", backup});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_NE(made.err.find("removed stale " + stale), std::string::npos) << made.err;
  for (const std::string& path : kept) EXPECT_TRUE(fs::exists(path)) << path;
  EXPECT_TRUE(fs::exists(backup));
}

}  // namespace
}  // namespace atlas::client
