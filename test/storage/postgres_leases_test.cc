// Several atlasd nodes on one PostgreSQL atlas, at the storage level: each node's connection
// leases the jobs it queues; another node cannot change a leased job, takes it over only once
// the lease ran out, and then the first node's commit writes nothing; job changes are announced
// to every node; a node with idle workers takes jobs that waited queued on a busy node; the
// change counts move with the graph; a node that leaves hands its jobs on.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "pg_test_server.h"
#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using test_pg::PgTestServer;
using ::testing::HasSubstr;
using testing_util::MakeSubmap;

constexpr int64_t kLeaseMs = 300;
constexpr int kMaxPolls = 200;  // bounds every wait below (20 s at 100 ms)

class PostgresLeasesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<PgTestServer*> server = PgTestServer::Shared();
    ASSERT_TRUE(server.ok()) << server.status();
    ASSERT_OK_AND_ASSIGN(url_, (*server)->CreateDatabase());
    a_ = OpenNode("node-a");
    b_ = OpenNode("node-b");
    ASSERT_NE(a_, nullptr);
    ASSERT_NE(b_, nullptr);
  }

  std::unique_ptr<AtlasDb> OpenNode(const std::string& node_id) {
    AtlasDb::Params params;
    params.path = url_;
    params.node_id = node_id;
    params.job_lease_ms = kLeaseMs;
    params.serving = AtlasDb::Params::Serving::kShared;
    absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(params);
    EXPECT_TRUE(db.ok()) << db.status();
    if (!db.ok()) return nullptr;
    NodeRecord self;
    self.host = "test";
    self.pid = 1;
    self.address = "127.0.0.1:1";
    EXPECT_TRUE((*db)->RegisterNode(self).ok());
    return std::move(db).value();
  }

  // Takes over expired jobs until one comes (the lease of kLeaseMs must run out first).
  std::vector<JobRecord> TakeWhenExpired(AtlasDb& db) {
    for (int poll = 0; poll < kMaxPolls; ++poll) {
      absl::StatusOr<std::vector<JobRecord>> taken = db.TakeExpiredJobs(8);
      EXPECT_TRUE(taken.ok()) << taken.status();
      if (!taken.ok() || !taken->empty()) return taken.ok() ? *taken : std::vector<JobRecord>();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return {};
  }

  std::string url_;
  std::unique_ptr<AtlasDb> a_;  // nodes "node-a" and "node-b", registered
  std::unique_ptr<AtlasDb> b_;
};

TEST_F(PostgresLeasesTest, ALeasedJobIsTakenOverOnlyAfterExpiryAndTheLoserCommitsNothing) {
  ASSERT_STATUS_OK(a_->InsertSubmapVersion(MakeSubmap("other", "r2"), "tree", false).status());
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       a_->InsertSubmapVersion(MakeSubmap("m", "r1"), "tree", true));
  EXPECT_EQ(inserted.job.owner_node, "node-a");
  EXPECT_GT(inserted.job.lease_expiry_unix_ms, 0);
  const uint64_t job_id = inserted.job.job_id;
  ASSERT_STATUS_OK(a_->UpdateJob(job_id, JobState::kRunning, "align 1/1 against other", ""));

  // While node a renews, node b neither changes the job nor takes it.
  const absl::Status foreign = b_->UpdateJob(job_id, JobState::kFailed, "x", "y");
  EXPECT_EQ(foreign.code(), absl::StatusCode::kFailedPrecondition) << foreign;
  EXPECT_THAT(foreign.message(), HasSubstr("node 'node-a'"));
  for (int renewal = 0; renewal < 3; ++renewal) {
    ASSERT_OK_AND_ASSIGN(const uint32_t held, a_->RenewLeases(3600 * 1000));
    EXPECT_EQ(held, 1u);
    ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> none, b_->TakeExpiredJobs(8));
    EXPECT_TRUE(none.empty());
    std::this_thread::sleep_for(std::chrono::milliseconds(kLeaseMs / 3));
  }

  // Node a stops renewing (as if killed): node b takes the job, queued and leased to b.
  const std::vector<JobRecord> taken = TakeWhenExpired(*b_);
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].job_id, job_id);
  EXPECT_EQ(taken[0].owner_node, "node-b");
  EXPECT_EQ(taken[0].state, JobState::kQueued);

  // Node a's late commit is refused whole: no edge, the job stays b's.
  EdgeRecord edge;
  edge.from_submap_id = "other";
  edge.to_submap_id = "m";
  edge.method = "test";
  AtlasDb::EdgeCommit late;
  late.expect_latest = {{"m", 1}};
  late.insert = {edge};
  late.job_id = job_id;
  late.job_reason = "a's result";
  const absl::StatusOr<std::vector<EdgeRecord>> refused = a_->CommitEdges(late);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << refused.status();
  EXPECT_THAT(refused.status().message(), HasSubstr("lease lost"));
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> no_edges, b_->ListEdges());
  EXPECT_TRUE(no_edges.empty());

  ASSERT_STATUS_OK(b_->UpdateJob(job_id, JobState::kRunning, "align 1/1 against other", ""));
  late.job_reason = "b's result";
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> committed, b_->CommitEdges(late));
  ASSERT_EQ(committed.size(), 1u);
  ASSERT_OK_AND_ASSIGN(const JobRecord done, a_->GetJob(job_id));
  EXPECT_EQ(done.state, JobState::kDone);
  EXPECT_EQ(done.reason, "b's result");
  EXPECT_EQ(done.owner_node, "node-b");
}

TEST_F(PostgresLeasesTest, AnIdleNodeTakesOnlyJobsThatWaitedQueuedOnAnother) {
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted running,
                       a_->InsertSubmapVersion(MakeSubmap("m1", "r1"), "tree", true));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted waiting,
                       a_->InsertSubmapVersion(MakeSubmap("m2", "r1"), "tree", true));
  ASSERT_STATUS_OK(a_->UpdateJob(running.job.job_id, JobState::kRunning, "prepare", ""));
  std::unique_ptr<AtlasDb> c = OpenNode("node-c");
  ASSERT_NE(c, nullptr);
  constexpr int64_t kWaitedMs = 500;

  // Not yet waited long enough; a node never takes its own jobs.
  ASSERT_OK_AND_ASSIGN(std::vector<JobRecord> taken, b_->TakeWaitingJobs(8, kWaitedMs));
  EXPECT_TRUE(taken.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * kWaitedMs));
  ASSERT_STATUS_OK(a_->RenewLeases(3600 * 1000).status());  // node a lives (and is busy)
  ASSERT_OK_AND_ASSIGN(taken, a_->TakeWaitingJobs(8, kWaitedMs));
  EXPECT_TRUE(taken.empty());

  // Node b takes the queued job, not the running one; node a can no longer start it.
  ASSERT_OK_AND_ASSIGN(taken, b_->TakeWaitingJobs(8, kWaitedMs));
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].job_id, waiting.job.job_id);
  EXPECT_EQ(taken[0].owner_node, "node-b");
  EXPECT_EQ(taken[0].state, JobState::kQueued);
  // Its wait starts again: node c does not take it straight on from b.
  ASSERT_OK_AND_ASSIGN(std::vector<JobRecord> not_again, c->TakeWaitingJobs(8, kWaitedMs));
  EXPECT_TRUE(not_again.empty());
  const absl::Status late = a_->UpdateJob(waiting.job.job_id, JobState::kRunning, "prepare", "");
  EXPECT_EQ(late.code(), absl::StatusCode::kFailedPrecondition) << late;
  EXPECT_THAT(late.message(), HasSubstr("lease lost"));
  ASSERT_OK_AND_ASSIGN(const JobRecord kept, a_->GetJob(running.job.job_id));
  EXPECT_EQ(kept.owner_node, "node-a");

  // Running jobs are never taken while their node lives.
  ASSERT_STATUS_OK(b_->UpdateJob(waiting.job.job_id, JobState::kRunning, "prepare", ""));
  ASSERT_OK_AND_ASSIGN(taken, c->TakeWaitingJobs(8, 0));
  EXPECT_TRUE(taken.empty());
}

TEST_F(PostgresLeasesTest, JobChangesAreAnnouncedAndTheGraphCountsMove) {
  ASSERT_STATUS_OK(b_->WaitJobChanges(0).status());  // b listens from here on
  ASSERT_OK_AND_ASSIGN(const AtlasDb::ChangeCounts before, b_->ReadChangeCounts());
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       a_->InsertSubmapVersion(MakeSubmap("m", "r1"), "tree", true));
  std::vector<AtlasDb::JobChange> seen;
  for (int poll = 0; poll < kMaxPolls && seen.empty(); ++poll) {
    ASSERT_OK_AND_ASSIGN(seen, b_->WaitJobChanges(100));
  }
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen[0].job_id, inserted.job.job_id);
  EXPECT_EQ(seen[0].owner_node, "node-a");
  ASSERT_OK_AND_ASSIGN(const AtlasDb::ChangeCounts after_upload, b_->ReadChangeCounts());
  EXPECT_GT(after_upload.graph, before.graph);
  EXPECT_EQ(after_upload.poses, before.poses);
  ASSERT_STATUS_OK(a_->UpdateJob(inserted.job.job_id, JobState::kRunning, "prepare", ""));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::ChangeCounts after_job, b_->ReadChangeCounts());
  EXPECT_EQ(after_job, after_upload);  // a job's progress is not a graph change
}

TEST_F(PostgresLeasesTest, ANodeThatLeavesHandsItsJobsOnAtOnce) {
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       a_->InsertSubmapVersion(MakeSubmap("m", "r1"), "tree", true));
  ASSERT_OK_AND_ASSIGN(std::vector<NodeRecord> nodes, b_->ListNodes());
  EXPECT_EQ(nodes.size(), 2u);
  ASSERT_STATUS_OK(a_->LeaveCluster());
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> taken, b_->TakeExpiredJobs(8));
  ASSERT_EQ(taken.size(), 1u);  // no wait for the lease
  EXPECT_EQ(taken[0].job_id, inserted.job.job_id);
  ASSERT_OK_AND_ASSIGN(nodes, b_->ListNodes());
  ASSERT_EQ(nodes.size(), 1u);
  EXPECT_EQ(nodes[0].node_id, "node-b");
  // A node that is still served holds the serving lock shared: a migrate cannot take it alone.
  AtlasDb::Params alone;
  alone.path = url_;
  alone.serving = AtlasDb::Params::Serving::kExclusive;
  const absl::StatusOr<std::unique_ptr<AtlasDb>> refused = AtlasDb::Open(alone);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(SqliteNodesTest, AnSqliteAtlasRefusesANodeId) {
  AtlasDb::Params params;
  params.path = ":memory:";
  params.node_id = "node-a";
  const absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(params);
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(db.status().message(), HasSubstr("PostgreSQL"));
}

}  // namespace
}  // namespace atlas::storage
