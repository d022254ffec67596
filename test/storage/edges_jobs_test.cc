// Edges, cascading deletes and the job lifecycle, on ":memory:" and on a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;
using testing_util::MakeEdge;

class EdgesJobsTest : public AtlasDbTest {};
STORAGE_INSTANTIATE_ALL_BACKENDS(EdgesJobsTest);

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST_P(EdgesJobsTest, EdgeTransformAndScoresRoundTripBitExactly) {
  Insert("a", "r1");
  Insert("b", "r2");
  EdgeRecord edge;
  edge.from_submap_id = "a";
  edge.to_submap_id = "b";
  edge.method = "align/fpfh+icp";
  edge.status = EdgeStatus::kRejected;
  edge.created_unix_ms = 1'700'000'000'000;
  const double c = std::cos(0.3), s = std::sin(0.3);
  edge.T_from_to << c, -s, 0.0, 16.5,  //
      s, c, 0.0, -1.0 / 3.0,           //
      0.0, 0.0, 1.0, 5e-324,           //
      0.0, 0.0, 0.0, 1.0;
  double nan_with_payload = 0.0;
  const uint64_t nan_bits = 0x7ff8'0000'dead'beefull;
  std::memcpy(&nan_with_payload, &nan_bits, sizeof(double));
  edge.scores = {{"fitness", 0.1 + 0.2},
                 {"negative_zero", -0.0},
                 {"denormal", 5e-324},
                 {"huge", 1.7976931348623157e308},
                 {"minus_inf", -std::numeric_limits<double>::infinity()},
                 {"nan", nan_with_payload},
                 {"third", 1.0 / 3.0},
                 {"integral", 3.0}};
  ASSERT_OK_AND_ASSIGN(const EdgeRecord stored, db().InsertEdge(edge));
  EXPECT_GT(stored.edge_id, 0);

  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 1u);
  const EdgeRecord& got = edges[0];
  EXPECT_EQ(got.edge_id, stored.edge_id);
  EXPECT_EQ(got.from_submap_id, "a");
  EXPECT_EQ(got.to_submap_id, "b");
  EXPECT_EQ(got.method, "align/fpfh+icp");
  EXPECT_EQ(got.status, EdgeStatus::kRejected);
  EXPECT_EQ(got.created_unix_ms, 1'700'000'000'000);
  for (int r = 0; r < 4; ++r) {
    for (int col = 0; col < 4; ++col) {
      EXPECT_TRUE(SameBits(got.T_from_to(r, col), edge.T_from_to(r, col))) << r << "," << col;
    }
  }
  ASSERT_EQ(got.scores.size(), edge.scores.size());
  for (const auto& [name, value] : edge.scores) {
    ASSERT_EQ(got.scores.count(name), 1u) << name;
    EXPECT_TRUE(SameBits(got.scores.at(name), value)) << name;
  }
}

TEST_P(EdgesJobsTest, EdgesWithoutScoresAndCreationTimeNow) {
  Insert("a", "r1");
  Insert("b", "r1");
  Insert("c", "r1");
  EdgeRecord edge = MakeEdge("a", "b", "odometry");
  edge.created_unix_ms = 0;
  ASSERT_OK_AND_ASSIGN(const EdgeRecord first, db().InsertEdge(edge));
  EXPECT_GT(first.created_unix_ms, 1'600'000'000'000);
  const int64_t second = AddEdge("b", "c");
  EXPECT_GT(second, first.edge_id);
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].edge_id, first.edge_id);
  EXPECT_TRUE(edges[0].scores.empty());
  EXPECT_EQ(edges[0].T_from_to(0, 3), 1.5);
  EXPECT_EQ(edges[1].edge_id, second);
}

TEST_P(EdgesJobsTest, EdgeToUnknownSubmapIsNotFoundNamingIt) {
  Insert("a", "r1");
  const absl::StatusOr<EdgeRecord> to_ghost = db().InsertEdge(MakeEdge("a", "ghost"));
  EXPECT_EQ(to_ghost.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(to_ghost.status().message(), HasSubstr("submap 'ghost' not found"));
  const absl::StatusOr<EdgeRecord> from_ghost = db().InsertEdge(MakeEdge("phantom", "a"));
  EXPECT_EQ(from_ghost.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(from_ghost.status().message(), HasSubstr("'phantom'"));
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  EXPECT_TRUE(edges.empty());
}

TEST_P(EdgesJobsTest, InvalidEdgesAreRejected) {
  Insert("a", "r1");
  Insert("b", "r1");
  EXPECT_EQ(db().InsertEdge(MakeEdge("a", "a")).status().code(),
            absl::StatusCode::kInvalidArgument);
  EdgeRecord bad_status = MakeEdge("a", "b");
  bad_status.status = static_cast<EdgeStatus>(0);
  EXPECT_EQ(db().InsertEdge(bad_status).status().code(), absl::StatusCode::kInvalidArgument);
  EdgeRecord nan_transform = MakeEdge("a", "b");
  nan_transform.T_from_to(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(db().InsertEdge(nan_transform).status().code(), absl::StatusCode::kInvalidArgument);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.edges, 0u);
}

TEST_P(EdgesJobsTest, ReplaceEdgesOfMatchesMethodPrefixExactly) {
  Insert("a", "r1");
  Insert("b", "r1");
  Insert("c", "r1");
  const int64_t relative = AddEdge("a", "b", "relative");
  AddEdge("a", "c", "align/fpfh");
  AddEdge("b", "a", "align/corr2d");
  const int64_t upper = AddEdge("c", "a", "ALIGN/upper");    // case differs
  const int64_t wildcard = AddEdge("b", "a", "alignXfpfh");  // LIKE's '_' would match
  const int64_t other = AddEdge("b", "c", "align/fpfh");     // does not touch a
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> none,
                       db().ReplaceEdgesOf("a", {"align/"}, {}));
  EXPECT_TRUE(none.empty());
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  std::vector<int64_t> left;
  for (const EdgeRecord& edge : edges) left.push_back(edge.edge_id);
  EXPECT_EQ(left, (std::vector<int64_t>{relative, upper, wildcard, other}));

  ASSERT_STATUS_OK(db().ReplaceEdgesOf("a", {""}, {}).status());
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> only_other, db().ListEdges());
  ASSERT_EQ(only_other.size(), 1u);
  EXPECT_EQ(only_other[0].edge_id, other);
}

TEST_P(EdgesJobsTest, ReplaceEdgesOfSwapsHintEdgesAtomically) {
  Insert("a", "r1");
  Insert("b", "r1");
  Insert("c", "r1");
  AddEdge("a", "b", "relative");
  const int64_t kept = AddEdge("a", "c", "align/fpfh");
  ASSERT_OK_AND_ASSIGN(
      const std::vector<EdgeRecord> stored,
      db().ReplaceEdgesOf("b", {"relative", "odometry"}, {MakeEdge("c", "b"), MakeEdge("b", "a")}));
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_GT(stored[0].edge_id, 0);
  ASSERT_OK_AND_ASSIGN(std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 3u);
  EXPECT_EQ(edges[0].edge_id, kept);
  EXPECT_EQ(edges[1].from_submap_id, "c");
  EXPECT_EQ(edges[2].from_submap_id, "b");

  // An edge to an unknown submap fails the whole replacement: the old edges stay.
  EXPECT_EQ(db().ReplaceEdgesOf("b", {""}, {MakeEdge("b", "ghost")}).status().code(),
            absl::StatusCode::kNotFound);
  ASSERT_OK_AND_ASSIGN(edges, db().ListEdges());
  EXPECT_EQ(edges.size(), 3u);
}

TEST_P(EdgesJobsTest, DeleteSubmapRemovesVersionsBlobsEdgesAndJobsOnly) {
  const uint64_t job_a = Insert("a", "r1", true).job.job_id;
  const uint64_t job_b1 = Insert("b", "r2", true).job.job_id;
  const uint64_t job_b2 = Insert("b", "r2", true).job.job_id;
  const uint64_t job_c = Insert("c", "r1", true).job.job_id;
  AddEdge("a", "b");
  AddEdge("b", "c");
  const int64_t a_c = AddEdge("a", "c");
  EdgeRecord scored = MakeEdge("c", "b");
  scored.scores = {{"fitness", 0.5}};
  ASSERT_STATUS_OK(db().InsertEdge(scored).status());

  ASSERT_OK_AND_ASSIGN(const AtlasDb::Deleted deleted, db().DeleteSubmap("b"));
  EXPECT_EQ(deleted.versions, 2u);
  EXPECT_EQ(deleted.edges, 3u);

  EXPECT_EQ(db().GetSubmap("b").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db().GetSubmapBlob("b", 1).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db().GetJob(job_b1).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db().GetJob(job_b2).status().code(), absl::StatusCode::kNotFound);
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].edge_id, a_c);

  // Everything else is untouched.
  ASSERT_OK_AND_ASSIGN(const std::string blob_a, db().GetSubmapBlob("a"));
  EXPECT_EQ(blob_a, "octree:a");
  ASSERT_OK_AND_ASSIGN(const std::string blob_c, db().GetSubmapBlob("c"));
  EXPECT_EQ(blob_c, "octree:c");
  ASSERT_STATUS_OK(db().GetJob(job_a).status());
  ASSERT_STATUS_OK(db().GetJob(job_c).status());
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.robots, 2u);  // robots stay registered
  EXPECT_EQ(counts.submaps, 2u);
  EXPECT_EQ(counts.versions, 2u);
  EXPECT_EQ(counts.edges, 1u);
  EXPECT_EQ(counts.jobs_active, 2u);

  const absl::StatusOr<AtlasDb::Deleted> again = db().DeleteSubmap("b");
  EXPECT_EQ(again.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(again.status().message(), HasSubstr("'b'"));
  // The id's numbering continues after its last version: nothing that named b v1 or v2 can
  // mistake the new map for the deleted one.
  EXPECT_EQ(Insert("b", "r2").submap.version, 3u);
}

TEST_P(EdgesJobsTest, JobLifecycle) {
  const AtlasDb::Inserted without_job = Insert("a", "r1", /*queue_job=*/false);
  EXPECT_EQ(without_job.job.job_id, 0u);
  const AtlasDb::Inserted inserted = Insert("b", "r1", /*queue_job=*/true);
  const JobRecord& queued = inserted.job;
  EXPECT_GT(queued.job_id, 0u);
  EXPECT_EQ(queued.submap_id, "b");
  EXPECT_EQ(queued.version, 1u);
  EXPECT_EQ(queued.state, JobState::kQueued);
  EXPECT_GT(queued.created_unix_ms, 1'600'000'000'000);

  ASSERT_OK_AND_ASSIGN(const JobRecord got, db().GetJob(queued.job_id));
  EXPECT_EQ(got.submap_id, "b");
  EXPECT_EQ(got.state, JobState::kQueued);
  EXPECT_EQ(got.created_unix_ms, queued.created_unix_ms);

  ASSERT_STATUS_OK(db().UpdateJob(queued.job_id, JobState::kRunning, "global_registration", ""));
  ASSERT_OK_AND_ASSIGN(const JobRecord running, db().GetJob(queued.job_id));
  EXPECT_EQ(running.state, JobState::kRunning);
  EXPECT_EQ(running.stage, "global_registration");
  EXPECT_GE(running.updated_unix_ms, queued.created_unix_ms);
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> active, db().ListJobs(true));
  ASSERT_EQ(active.size(), 1u);
  EXPECT_EQ(active[0].job_id, queued.job_id);

  ASSERT_STATUS_OK(db().UpdateJob(queued.job_id, JobState::kDone, "validation", "edge to a"));
  ASSERT_OK_AND_ASSIGN(const JobRecord done, db().GetJob(queued.job_id));
  EXPECT_EQ(done.state, JobState::kDone);
  EXPECT_EQ(done.reason, "edge to a");
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> none_active, db().ListJobs(true));
  EXPECT_TRUE(none_active.empty());
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> all, db().ListJobs(false));
  EXPECT_EQ(all.size(), 1u);

  const absl::Status unknown = db().UpdateJob(987654, JobState::kDone, "", "");
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.message(), HasSubstr("987654"));
  const absl::StatusOr<JobRecord> missing = db().GetJob(987654);
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("987654"));
  EXPECT_EQ(db().UpdateJob(queued.job_id, static_cast<JobState>(0), "", "").code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_P(EdgesJobsTest, RequeueSetsRunningBackToQueuedOldestFirst) {
  std::vector<uint64_t> ids;
  for (const char* id : {"a", "b", "c", "d", "e"}) ids.push_back(Insert(id, "r1", true).job.job_id);
  ASSERT_STATUS_OK(db().UpdateJob(ids[1], JobState::kRunning, "refine", ""));
  ASSERT_STATUS_OK(db().UpdateJob(ids[2], JobState::kDone, "validate", "ok"));
  ASSERT_STATUS_OK(db().UpdateJob(ids[3], JobState::kRunning, "features", ""));
  ASSERT_STATUS_OK(db().UpdateJob(ids[4], JobState::kFailed, "features", "too few keypoints"));

  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> requeued, db().RequeueUnfinishedJobs());
  ASSERT_EQ(requeued.size(), 3u);
  EXPECT_EQ(requeued[0].job_id, ids[0]);
  EXPECT_EQ(requeued[1].job_id, ids[1]);
  EXPECT_EQ(requeued[2].job_id, ids[3]);
  for (const JobRecord& job : requeued) EXPECT_EQ(job.state, JobState::kQueued) << job.job_id;
  EXPECT_EQ(requeued[1].stage, "refine");  // the last stage reached stays visible

  ASSERT_OK_AND_ASSIGN(const JobRecord done, db().GetJob(ids[2]));
  EXPECT_EQ(done.state, JobState::kDone);
  ASSERT_OK_AND_ASSIGN(const JobRecord failed, db().GetJob(ids[4]));
  EXPECT_EQ(failed.state, JobState::kFailed);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.jobs_queued, 3u);
  EXPECT_EQ(counts.jobs_running, 0u);
  EXPECT_EQ(counts.jobs_active, 3u);
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> again, db().RequeueUnfinishedJobs());
  EXPECT_EQ(again.size(), 3u);
}

}  // namespace
}  // namespace atlas::storage
