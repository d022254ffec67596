// Several real atlasd nodes on one PostgreSQL atlas (the test binary's own server, test/pg),
// over gRPC, with tiles cut from a real map (fr_078_tidyup):
//   - three nodes, robots uploading to different nodes, end with the same components and edges
//     as one node given the same uploads; a watcher on one node sees the jobs of all three, and
//     every node answers with the same graph and GetStatus lists the three nodes alive;
//   - robots uploading to one busy node keep an idle node busy too: it takes the jobs waiting
//     in the busy node's queue;
//   - a node SIGKILLed in the middle of an alignment job loses the job's lease, another node
//     takes the job over after the lease ran out and finishes it, no edge is written twice,
//     every acknowledged upload is stored byte-identical, and the killed node started again
//     joins as a new node whose upload the others serve at once (no stale version).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <iostream>
#include <set>
#include <sstream>
#include <thread>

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
constexpr int kMaxPolls = 3000;  // 10 ms each: bounds the waits for a stage or a status

struct Node {
  AtlasdProcess process;
  std::unique_ptr<AtlasSession> session;
};

// Components (members sorted) and edges (ends, method, status), each sorted: what must agree
// between two atlases built from the same uploads, whatever the ids and times.
std::string AtlasFingerprint(const v1::GetGraphResponse& graph) {
  std::vector<std::string> lines;
  for (const v1::Component& component : graph.components()) {
    std::vector<std::string> members(component.submap_ids().begin(), component.submap_ids().end());
    std::sort(members.begin(), members.end());
    std::string line = "component " + component.component_id() + ":";
    for (const std::string& member : members) line += " " + member;
    lines.push_back(line);
  }
  for (const v1::GraphEdge& edge : graph.edges()) {
    lines.push_back("edge " + edge.from_submap_id() + " -> " + edge.to_submap_id() + " " +
                    edge.method() + " " + v1::EdgeStatus_Name(edge.status()));
  }
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

class AtlasdNodesPostgresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("atlasd_nodes");
    ASSERT_FALSE(dir_.empty());
    scenario_ = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
    ASSERT_NE(scenario_, nullptr) << "cannot read fr_078_tidyup.bt";
    tiles_ = scenario_->Six();
    ASSERT_EQ(tiles_.size(), 6u);
  }

  void TearDown() override {
    for (Node& node : nodes_) {
      node.session.reset();
      if (node.process.pid > 0) StopAtlasd(node.process, SIGKILL, std::chrono::seconds(10));
    }
    RemoveUnlessFailed(dir_);
  }

  std::string NewDatabase() {
    absl::StatusOr<std::string> url = FreshAtlas(Backend::kPostgres, dir_, "");
    EXPECT_TRUE(url.ok()) << url.status();
    return url.ok() ? *url : std::string();
  }

  // Starts a node of one worker on `url` with short leases (2 s, renewed every 0.5 s) and
  // `more_flags`; its index in nodes_.
  size_t StartNode(const std::string& url, const std::string& name,
                   const std::vector<std::string>& more_flags = {}) {
    Node node;
    std::vector<std::string> flags = NodeFlags(Backend::kPostgres, url, 1);
    flags.insert(flags.end(), more_flags.begin(), more_flags.end());
    node.process = SpawnAtlasd(ATLASD_PATH, flags, dir_ + "/" + name, kStartWait);
    EXPECT_FALSE(node.process.address.empty()) << ReadWholeFile(node.process.stderr_path);
    if (!node.process.address.empty()) {
      node.session = std::make_unique<AtlasSession>(node.process.address);
    }
    nodes_.push_back(std::move(node));
    return nodes_.size() - 1;
  }

  AtlasSession& session(size_t node) { return *nodes_[node].session; }

  v1::PoseHint RelativeToFirst(size_t tile) const {
    return RelativePoseHint(tiles_[0].id,
                            tiles_[0].T_map_submap.inverse() * tiles_[tile].T_map_submap);
  }

  // Uploads tile 0 (unknown pose) through `first`, waits for it, then tiles 1..5 (relative to
  // tile 0) through the nodes in `through` in turn; waits for every job on `watcher`'s log.
  void UploadAll(size_t first, const std::vector<size_t>& through, size_t watcher) {
    auto job = session(first).Upload(TidyupScenario::RobotOf(0), tiles_[0], UnknownPoseHint());
    ASSERT_TRUE(job.ok()) << job.status();
    ExpectDone(session(watcher), {*job});
    std::vector<uint64_t> jobs;
    for (size_t tile = 1; tile < tiles_.size(); ++tile) {
      AtlasSession& uploader = session(through[(tile - 1) % through.size()]);
      auto queued =
          uploader.Upload(TidyupScenario::RobotOf(tile), tiles_[tile], RelativeToFirst(tile));
      ASSERT_TRUE(queued.ok()) << tiles_[tile].id << ": " << queued.status();
      jobs.push_back(*queued);
    }
    ExpectDone(session(watcher), jobs);
  }

  static void ExpectDone(AtlasSession& watcher, const std::vector<uint64_t>& jobs) {
    auto ended = watcher.jobs().WaitForEnd(jobs, kJobWait);
    ASSERT_TRUE(ended.ok()) << ended.status();
    for (const v1::Job& job : *ended) {
      EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.submap_id() << ": " << job.reason();
    }
  }

  std::string Fingerprint(size_t node) {
    auto graph = session(node).client().GetGraph();
    EXPECT_TRUE(graph.ok()) << graph.status();
    return graph.ok() ? AtlasFingerprint(*graph) : std::string();
  }

  // Every tile stored byte-identical, read through a connection of this test's own.
  void ExpectStoredByteIdentical(const std::string& url) {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{url});
    ASSERT_TRUE(db.ok()) << db.status();
    for (const SubmapCut& tile : tiles_) {
      auto blob = (*db)->GetSubmapBlob(tile.id, 1);
      ASSERT_TRUE(blob.ok()) << tile.id << ": " << blob.status();
      EXPECT_TRUE(*blob == tile.EncodeBinary()) << tile.id;
    }
  }

  std::string dir_;
  std::unique_ptr<TidyupScenario> scenario_;
  std::vector<SubmapCut> tiles_;
  std::vector<Node> nodes_;
};

TEST_F(AtlasdNodesPostgresTest, ThreeNodesBuildTheAtlasOneNodeBuilds) {
  const std::string one_url = NewDatabase();
  const size_t alone = StartNode(one_url, "alone");
  ASSERT_NE(nodes_[alone].session, nullptr);
  UploadAll(alone, {alone}, alone);
  const std::string expected = Fingerprint(alone);
  ASSERT_NE(expected.find("component"), std::string::npos) << expected;

  const std::string url = NewDatabase();
  const size_t a = StartNode(url, "a"), b = StartNode(url, "b"), c = StartNode(url, "c");
  for (size_t node : {a, b, c}) ASSERT_NE(nodes_[node].session, nullptr);
  // Node a's watcher waits for the jobs every node runs.
  UploadAll(a, {a, b, c}, a);
  for (size_t node : {a, b, c}) EXPECT_EQ(Fingerprint(node), expected) << "node " << node;
  ExpectStoredByteIdentical(url);

  // Every node ran jobs; status shows the three nodes alive.
  auto jobs = session(c).client().ListJobs(false);
  ASSERT_TRUE(jobs.ok()) << jobs.status();
  std::set<std::string> runners;
  for (const v1::Job& job : *jobs) runners.insert(job.owner_node());
  EXPECT_EQ(runners.size(), 3u);
  auto status = session(b).client().GetStatus();
  ASSERT_TRUE(status.ok()) << status.status();
  ASSERT_EQ(status->nodes_size(), 3) << status->DebugString();
  for (const v1::NodeStatus& node : status->nodes()) {
    EXPECT_TRUE(node.alive()) << node.DebugString();
    EXPECT_EQ(runners.count(node.node_id()), 1u) << node.node_id();
  }
  EXPECT_EQ(runners.count(status->node_id()), 1u);
}

TEST_F(AtlasdNodesPostgresTest, AnIdleNodeRunsJobsQueuedOnABusyOne) {
  const std::string url = NewDatabase();
  // Jobs waiting 0.2 s are shared: full searches queued on one worker wait longer than that.
  const std::vector<std::string> share = {"--job-share-after-seconds", "0.2"};
  const size_t busy = StartNode(url, "busy", share), idle = StartNode(url, "idle", share);
  for (size_t node : {busy, idle}) ASSERT_NE(nodes_[node].session, nullptr);
  // Every upload, of unknown pose, goes to the busy node at once.
  std::vector<uint64_t> jobs;
  for (size_t tile = 0; tile < tiles_.size(); ++tile) {
    auto job = session(busy).Upload(TidyupScenario::RobotOf(tile), tiles_[tile], UnknownPoseHint());
    ASSERT_TRUE(job.ok()) << tiles_[tile].id << ": " << job.status();
    jobs.push_back(*job);
  }
  ExpectDone(session(idle), jobs);

  auto status = session(idle).client().GetStatus();
  ASSERT_TRUE(status.ok()) << status.status();
  auto listed = session(busy).client().ListJobs(false);
  ASSERT_TRUE(listed.ok()) << listed.status();
  int run_by_idle = 0;
  for (const v1::Job& job : *listed) {
    if (job.owner_node() == status->node_id()) ++run_by_idle;
  }
  std::cout << "[ shared   ] " << run_by_idle << " of " << listed->size()
            << " jobs ran on the idle node\n";
  EXPECT_GE(run_by_idle, 1);
  EXPECT_LT(run_by_idle, static_cast<int>(listed->size()));  // the first ran where it was queued
  ExpectStoredByteIdentical(url);
}

TEST_F(AtlasdNodesPostgresTest, AJobOfAKilledNodeFinishesOnAnotherNodeOnce) {
  const std::string url = NewDatabase();
  const size_t a = StartNode(url, "a"), b = StartNode(url, "b");
  for (size_t node : {a, b}) ASSERT_NE(nodes_[node].session, nullptr);
  // Tiles 0..4 linked through node a; tile 5 of unknown pose then needs a full search there.
  auto first = session(a).Upload(TidyupScenario::RobotOf(0), tiles_[0], UnknownPoseHint());
  ASSERT_TRUE(first.ok()) << first.status();
  ExpectDone(session(b), {*first});
  std::vector<uint64_t> linked;
  for (size_t tile = 1; tile + 1 < tiles_.size(); ++tile) {
    auto job =
        session(a).Upload(TidyupScenario::RobotOf(tile), tiles_[tile], RelativeToFirst(tile));
    ASSERT_TRUE(job.ok()) << job.status();
    linked.push_back(*job);
  }
  ExpectDone(session(b), linked);
  auto searched = session(a).Upload("robot-lost", tiles_[5], UnknownPoseHint());
  ASSERT_TRUE(searched.ok()) << searched.status();

  // Node b's watcher sees node a align; node a is killed in the middle.
  bool aligning = false;
  for (int poll = 0; poll < kMaxPolls && !aligning; ++poll) {
    for (const std::string& stage : session(b).jobs().Stages(*searched)) {
      aligning = aligning || stage.rfind("align ", 0) == 0;
    }
    if (!aligning) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(aligning) << "node a never reported an alignment stage";
  StopAtlasd(nodes_[a].process, SIGKILL, std::chrono::seconds(10));
  nodes_[a].session.reset();
  auto killed = session(b).client().GetJob(*searched);
  ASSERT_TRUE(killed.ok()) << killed.status();
  ASSERT_EQ(killed->state(), v1::JOB_STATE_RUNNING) << "the job ended before the kill";
  const std::string node_a = killed->owner_node();

  auto ended = session(b).jobs().WaitForEnd({*searched}, kJobWait);
  ASSERT_TRUE(ended.ok()) << ended.status();
  EXPECT_EQ((*ended)[0].state(), v1::JOB_STATE_DONE) << (*ended)[0].reason();
  auto status_b = session(b).client().GetStatus();
  ASSERT_TRUE(status_b.ok()) << status_b.status();
  EXPECT_EQ((*ended)[0].owner_node(), status_b->node_id());
  EXPECT_NE((*ended)[0].owner_node(), node_a);

  // No edge twice: the killed node's run left nothing beside the one that finished.
  auto graph = session(b).client().GetGraph();
  ASSERT_TRUE(graph.ok()) << graph.status();
  std::set<std::string> edges;
  for (const v1::GraphEdge& edge : graph->edges()) {
    const std::string key = edge.from_submap_id() + " " + std::to_string(edge.from_version()) +
                            " " + edge.to_submap_id() + " " + edge.method();
    EXPECT_TRUE(edges.insert(key).second) << "edge twice: " << key;
  }
  ExpectStoredByteIdentical(url);

  // Node a, started again, joins as a new node; its new version is what node b serves next.
  const size_t again = StartNode(url, "a_again");
  ASSERT_NE(nodes_[again].session, nullptr);
  const SubmapCut newer = scenario_->NewVersionOfLast();
  auto served = session(b).client().GetGraph();  // node b has read version 1 before
  ASSERT_TRUE(served.ok()) << served.status();
  auto upload = session(again).Upload("robot-lost", newer, UnknownPoseHint());
  ASSERT_TRUE(upload.ok()) << upload.status();
  auto graph_b = session(b).client().GetGraph();  // at once: no stale view of version 1
  ASSERT_TRUE(graph_b.ok()) << graph_b.status();
  uint32_t version_b = 0;
  for (const v1::GraphNode& node : graph_b->nodes()) {
    if (node.submap_id() == newer.id) version_b = node.version();
  }
  EXPECT_EQ(version_b, 2u);
  std::ostringstream bytes;
  auto info = session(b).client().GetSubmap(newer.id, 0, bytes);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->version(), 2u);
  EXPECT_TRUE(bytes.str() == newer.EncodeBinary());
  ExpectDone(session(b), {*upload});
  auto status = session(again).client().GetStatus();
  ASSERT_TRUE(status.ok()) << status.status();
  bool joined = false;
  for (const v1::NodeStatus& node : status->nodes()) {
    if (node.node_id() == status->node_id()) joined = node.alive();
  }
  EXPECT_TRUE(joined) << status->DebugString();
}

}  // namespace
}  // namespace atlas::integration
