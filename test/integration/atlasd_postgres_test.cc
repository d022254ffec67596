// The real atlasd on a PostgreSQL atlas (the test binary's own server, test/pg), over gRPC:
// robots upload tiles cut from a real map (fr_078_tidyup) with relative pose hints, the submaps
// are listed, stored byte-identical and merged into one region; a second atlasd on the same
// database joins as a second node; atlasd is stopped and started again and serves the same atlas. A
// URL carrying a password is refused before anything is opened, without repeating the password.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <sstream>

#include "atlas/storage/atlas_db.h"
#include "atlas_backend.h"
#include "atlas_session.h"
#include "atlasd_process.h"
#include "e2e_scenario.h"
#include "submap_cuts.h"

namespace atlas::integration {
namespace {

using bench::SubmapCut;

constexpr uint64_t kPoseSeed = 20261215;
constexpr size_t kTiles = 3;

std::string OctreeBytes(const octomap::OcTree& tree) {
  std::stringstream out;
  tree.writeBinaryConst(out);
  return out.str();
}

class AtlasdPostgresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("atlasd_pg");
    ASSERT_FALSE(dir_.empty());
    absl::StatusOr<std::string> url = FreshAtlas(Backend::kPostgres, dir_, "");
    ASSERT_TRUE(url.ok()) << url.status();
    url_ = *url;
    scenario_ = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
    ASSERT_NE(scenario_, nullptr) << "cannot read fr_078_tidyup.bt";
  }

  void TearDown() override {
    session_.reset();
    if (process_.pid > 0) StopAtlasd(process_, SIGKILL, std::chrono::seconds(10));
    RemoveUnlessFailed(dir_);
  }

  void Start(const std::string& name) {
    process_ = SpawnAtlasd(ATLASD_PATH, {"--db", url_, "--listen", "127.0.0.1:0", "--workers", "2"},
                           dir_ + "/" + name, kStartWait);
    ASSERT_FALSE(process_.address.empty()) << ReadWholeFile(process_.stderr_path);
    session_ = std::make_unique<AtlasSession>(process_.address);
  }

  // Every listed submap without its upload time (the rest must survive a restart unchanged).
  std::string ListText() {
    auto listed = session_->client().ListSubmaps("");
    EXPECT_TRUE(listed.ok()) << listed.status();
    std::string text;
    for (v1::SubmapInfo info : listed.ok() ? *listed : std::vector<v1::SubmapInfo>()) {
      info.clear_uploaded_unix_ms();
      text += info.DebugString();
    }
    return text;
  }

  std::string RegionBytes(const std::string& reference) {
    auto region = session_->QueryRegion(TidyupArea(), reference);
    EXPECT_TRUE(region.ok()) << region.status();
    if (!region.ok() || region->tree == nullptr) return {};
    EXPECT_EQ(region->info.submap_ids_size(), static_cast<int>(kTiles));
    return OctreeBytes(*region->tree);
  }

  std::string url_;
  std::string dir_;
  std::unique_ptr<TidyupScenario> scenario_;
  AtlasdProcess process_;
  std::unique_ptr<AtlasSession> session_;
};

TEST_F(AtlasdPostgresTest, UploadListRegionAndRestartKeepEverything) {
  const std::vector<SubmapCut> all = scenario_->Six();
  ASSERT_GE(all.size(), kTiles);
  Start("first");
  std::vector<uint64_t> jobs;
  for (size_t i = 0; i < kTiles; ++i) {
    const v1::PoseHint hint =
        i == 0 ? UnknownPoseHint()
               : RelativePoseHint(all[0].id, all[0].T_map_submap.inverse() * all[i].T_map_submap);
    auto job = session_->Upload(TidyupScenario::RobotOf(i), all[i], hint);
    ASSERT_TRUE(job.ok()) << all[i].id << ": " << job.status();
    jobs.push_back(*job);
  }
  auto ended = session_->jobs().WaitForEnd(jobs, kJobWait);
  ASSERT_TRUE(ended.ok()) << ended.status();
  for (const v1::Job& job : *ended) {
    EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.submap_id() << ": " << job.reason();
  }

  // Stored byte-identical, read back through a connection of this test's own.
  {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{url_});
    ASSERT_TRUE(db.ok()) << db.status();
    for (size_t i = 0; i < kTiles; ++i) {
      auto blob = (*db)->GetSubmapBlob(all[i].id);
      ASSERT_TRUE(blob.ok()) << blob.status();
      EXPECT_TRUE(*blob == all[i].EncodeBinary()) << all[i].id;
    }
  }
  const std::string list_before = ListText();
  for (size_t i = 0; i < kTiles; ++i) {
    EXPECT_NE(list_before.find("submap_id: \"" + all[i].id + "\""), std::string::npos)
        << list_before;
  }
  auto graph = session_->OptimisedGraph();
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_EQ(graph->components_size(), 1) << graph->DebugString();
  const std::string graph_before = graph->DebugString();
  const std::string region_before = RegionBytes(all[0].id);
  ASSERT_FALSE(region_before.empty());

  // A second atlasd on the same database joins as a second node and serves the same atlas.
  {
    AtlasdProcess second = SpawnAtlasd(ATLASD_PATH, {"--db", url_, "--listen", "127.0.0.1:0"},
                                       dir_ + "/second", kStartWait);
    ASSERT_FALSE(second.address.empty()) << ReadWholeFile(dir_ + "/second.err");
    AtlasSession other(second.address);
    auto status = other.client().GetStatus();
    ASSERT_TRUE(status.ok()) << status.status();
    EXPECT_EQ(status->nodes_size(), 2) << status->DebugString();
    auto other_graph = other.client().GetGraph();
    ASSERT_TRUE(other_graph.ok()) << other_graph.status();
    EXPECT_EQ(other_graph->components_size(), 1);
    const std::optional<int> left = StopAtlasd(second, SIGTERM, kStartWait);
    ASSERT_TRUE(left.has_value());
    EXPECT_TRUE(WIFEXITED(*left) && WEXITSTATUS(*left) == 0);
  }

  const std::optional<int> stopped = StopAtlasd(process_, SIGTERM, kStartWait);
  ASSERT_TRUE(stopped.has_value());
  EXPECT_TRUE(WIFEXITED(*stopped) && WEXITSTATUS(*stopped) == 0);
  Start("restarted");
  EXPECT_EQ(ListText(), list_before);
  auto graph_again = session_->OptimisedGraph();
  ASSERT_TRUE(graph_again.ok()) << graph_again.status();
  EXPECT_EQ(graph_again->DebugString(), graph_before);
  EXPECT_TRUE(RegionBytes(all[0].id) == region_before);
}

TEST_F(AtlasdPostgresTest, AUrlWithAPasswordIsRefusedWithoutRepeatingIt) {
  const std::string with_password = "postgresql://atlas:hunter2@127.0.0.1:1/atlas";
  AtlasdProcess refused =
      SpawnAtlasd(ATLASD_PATH, {"--db", with_password, "--listen", "127.0.0.1:0"},
                  dir_ + "/refused", std::chrono::seconds(10));
  const std::optional<int> exit =
      refused.pid > 0 ? WaitForExit(refused.pid, kStartWait) : refused.exit_status;
  const std::string err = ReadWholeFile(dir_ + "/refused.err");
  ASSERT_TRUE(exit.has_value()) << err;
  EXPECT_TRUE(WIFEXITED(*exit) && WEXITSTATUS(*exit) != 0);
  EXPECT_NE(err.find("PGPASSWORD"), std::string::npos) << err;
  EXPECT_EQ(err.find("hunter2"), std::string::npos) << err;
}

}  // namespace
}  // namespace atlas::integration
