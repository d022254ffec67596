// CommitEdges: the one write of an alignment job's outcome, all or nothing. On ":memory:" and on
// a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;
using testing_util::MakeEdge;

class CommitEdgesTest : public AtlasDbTest {
 protected:
  // a v1, b v1 and v2, c v1; a hint edge a -> b and an alignment edge b -> c.
  void SetUp() override {
    AtlasDbTest::SetUp();
    Insert("a", "r1");
    Insert("b", "r1");
    Insert("b", "r1");
    Insert("c", "r2");
    hint_ = AddEdge("a", "b", "relative");
    stale_ = AddEdge("b", "c", "align/fpfh");
  }
  std::vector<EdgeRecord> Edges() {
    absl::StatusOr<std::vector<EdgeRecord>> edges = db().ListEdges();
    EXPECT_TRUE(edges.ok()) << edges.status();
    return edges.ok() ? *edges : std::vector<EdgeRecord>{};
  }
  // The commit a refinement of the hint would make: drop the stale alignment edge, insert the
  // refined edge and a new alignment edge, mark the hint superseded by the refined one.
  AtlasDb::EdgeCommit RefineCommit() {
    AtlasDb::EdgeCommit commit;
    commit.expect_latest = {{"a", 1}, {"b", 2}};
    commit.remove = {stale_};
    commit.insert = {MakeEdge("a", "b", "refine/icp"), MakeEdge("c", "b", "align/fpfh")};
    commit.insert[0].information = Information6d::Identity() * 400.0;
    commit.status_changes = {{hint_, EdgeStatus::kSuperseded, /*superseded_by_insert=*/0}};
    return commit;
  }

  int64_t hint_ = 0;
  int64_t stale_ = 0;
};
STORAGE_INSTANTIATE_ALL_BACKENDS(CommitEdgesTest);

TEST_P(CommitEdgesTest, RemovesInsertsAndChangesStatusesTogether) {
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> inserted, db().CommitEdges(RefineCommit()));
  ASSERT_EQ(inserted.size(), 2u);
  EXPECT_GT(inserted[0].edge_id, stale_);
  EXPECT_GT(inserted[1].edge_id, inserted[0].edge_id);
  EXPECT_EQ(inserted[0].from_version, 1u);
  EXPECT_EQ(inserted[0].to_version, 2u);
  EXPECT_EQ(inserted[0].information, Information6d::Identity() * 400.0);

  const std::vector<EdgeRecord> edges = Edges();
  ASSERT_EQ(edges.size(), 3u);
  EXPECT_EQ(edges[0].edge_id, hint_);
  EXPECT_EQ(edges[0].status, EdgeStatus::kSuperseded);
  EXPECT_EQ(edges[0].superseded_by, inserted[0].edge_id);
  EXPECT_EQ(edges[1].edge_id, inserted[0].edge_id);
  EXPECT_EQ(edges[1].method, "refine/icp");
  EXPECT_EQ(edges[2].edge_id, inserted[1].edge_id);
  EXPECT_EQ(edges[2].from_submap_id, "c");
}

TEST_P(CommitEdgesTest, AStaleVersionAbortsNamingTheSubmapAndWritesNothing) {
  const std::vector<EdgeRecord> before = Edges();
  Insert("b", "r1");  // b moved on to v3 while the job aligned against v2
  const absl::StatusOr<std::vector<EdgeRecord>> aborted = db().CommitEdges(RefineCommit());
  EXPECT_EQ(aborted.status().code(), absl::StatusCode::kAborted);
  EXPECT_THAT(aborted.status().message(), HasSubstr("submap 'b' is at version 3, not version 2"));
  const std::vector<EdgeRecord> after = Edges();
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].edge_id, before[i].edge_id);
    EXPECT_EQ(after[i].status, before[i].status);
  }
}

TEST_P(CommitEdgesTest, ADeletedSubmapAbortsToo) {
  ASSERT_STATUS_OK(db().DeleteSubmap("a").status());
  AtlasDb::EdgeCommit commit;
  commit.expect_latest = {{"a", 1}};
  commit.insert = {MakeEdge("b", "c")};
  const absl::StatusOr<std::vector<EdgeRecord>> aborted = db().CommitEdges(commit);
  EXPECT_EQ(aborted.status().code(), absl::StatusCode::kAborted);
  EXPECT_THAT(aborted.status().message(), HasSubstr("submap 'a' was deleted"));
  EXPECT_EQ(Edges().size(), 1u);  // b -> c only
}

TEST_P(CommitEdgesTest, AFailureAtAnyStepWritesNothing) {
  {
    AtlasDb::EdgeCommit gone = RefineCommit();
    gone.remove.push_back(stale_ + 1000);
    EXPECT_EQ(db().CommitEdges(gone).status().code(), absl::StatusCode::kNotFound);
  }
  {
    AtlasDb::EdgeCommit ghost_end = RefineCommit();
    ghost_end.insert.push_back(MakeEdge("a", "ghost"));
    const absl::StatusOr<std::vector<EdgeRecord>> failed = db().CommitEdges(ghost_end);
    EXPECT_EQ(failed.status().code(), absl::StatusCode::kNotFound);
    EXPECT_THAT(failed.status().message(), HasSubstr("'ghost'"));
  }
  {
    AtlasDb::EdgeCommit unknown_change = RefineCommit();
    unknown_change.status_changes.push_back({stale_ + 1000, EdgeStatus::kRejected});
    EXPECT_EQ(db().CommitEdges(unknown_change).status().code(), absl::StatusCode::kNotFound);
  }
  const std::vector<EdgeRecord> edges = Edges();
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].edge_id, hint_);
  EXPECT_EQ(edges[0].status, EdgeStatus::kAccepted);
  EXPECT_EQ(edges[1].edge_id, stale_);
  // The rolled-back inserts burned ids (AUTOINCREMENT), but nothing else is left of them.
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> inserted, db().CommitEdges(RefineCommit()));
  EXPECT_EQ(Edges().size(), 3u);
  EXPECT_GT(inserted[0].edge_id, stale_);
}

TEST_P(CommitEdgesTest, InvalidStatusChangesAreRefusedBeforeAnythingIsWritten) {
  const auto refused = [&](AtlasDb::EdgeCommit::StatusChange change) {
    AtlasDb::EdgeCommit commit = RefineCommit();
    commit.status_changes = {change};
    return db().CommitEdges(commit).status();
  };
  EXPECT_EQ(refused({hint_, EdgeStatus::kSuperseded, 2}).code(),
            absl::StatusCode::kInvalidArgument);  // only 2 inserts
  EXPECT_EQ(refused({hint_, EdgeStatus::kSuperseded, -2}).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(refused({hint_, EdgeStatus::kSuperseded, -1}).code(),
            absl::StatusCode::kInvalidArgument);  // names no replacement
  EXPECT_EQ(refused({hint_, EdgeStatus::kRejected, 0}).code(),
            absl::StatusCode::kInvalidArgument);  // a replacement for a non-superseded status
  EXPECT_EQ(refused({hint_, EdgeStatus::kSuperseded, 0, stale_}).code(),
            absl::StatusCode::kInvalidArgument);  // both an insert and an edge id
  EXPECT_EQ(refused({hint_, static_cast<EdgeStatus>(0)}).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Edges().size(), 2u);

  // An existing edge as the replacement.
  AtlasDb::EdgeCommit by_existing;
  by_existing.status_changes = {{hint_, EdgeStatus::kSuperseded, -1, stale_}};
  ASSERT_STATUS_OK(db().CommitEdges(by_existing).status());
  ASSERT_OK_AND_ASSIGN(const EdgeRecord hint, db().GetEdge(hint_));
  EXPECT_EQ(hint.superseded_by, stale_);
}

TEST_P(CommitEdgesTest, AnEmptyCommitChecksVersionsOnly) {
  AtlasDb::EdgeCommit commit;
  commit.expect_latest = {{"c", 1}};
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> inserted, db().CommitEdges(commit));
  EXPECT_TRUE(inserted.empty());
  commit.expect_latest = {{"c", 2}};
  EXPECT_EQ(db().CommitEdges(commit).status().code(), absl::StatusCode::kAborted);
}

}  // namespace
}  // namespace atlas::storage
