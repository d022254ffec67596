// Deleting a submap (version numbering after it, the relink callback in the same unit), anchor
// pins and job kinds. On ":memory:" and on a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;
using testing_util::MakeEdge;

class DeletePinsJobsTest : public AtlasDbTest {};
STORAGE_INSTANTIATE_ALL_BACKENDS(DeletePinsJobsTest);

TEST_P(DeletePinsJobsTest, VersionsContinueAfterADeleteAndAreNeverReused) {
  Insert("a", "r1");
  Insert("a", "r1");
  Insert("b", "r1");
  ASSERT_STATUS_OK(db().DeleteSubmap("a").status());
  EXPECT_EQ(Insert("a", "r1").submap.version, 3u);
  EXPECT_EQ(db().GetSubmap("a", 1).status().code(), absl::StatusCode::kNotFound);
  ASSERT_STATUS_OK(db().DeleteSubmap("a").status());
  ASSERT_STATUS_OK(db().DeleteSubmap("b").status());
  // Another robot may take the id over once it is gone; the numbering still continues.
  EXPECT_EQ(Insert("a", "r2").submap.version, 4u);
  EXPECT_EQ(Insert("b", "r1").submap.version, 2u);
  EXPECT_EQ(Insert("fresh", "r1").submap.version, 1u);
}

TEST_P(DeletePinsJobsTest, RelinkRunsInsideTheDeleteAndItsEdgesCommitWithIt) {
  // a <- b <- c by odometry; deleting b joins c to a.
  Insert("a", "r1");
  Insert("b", "r1");
  Insert("c", "r1");
  AddEdge("a", "b", "odometry");
  AddEdge("b", "c", "odometry");
  int calls = 0;
  ASSERT_OK_AND_ASSIGN(
      const AtlasDb::Deleted deleted, db().DeleteSubmap("b", [&](AtlasDb& inside) -> absl::Status {
        ++calls;
        // The delete is already visible to the callback.
        EXPECT_EQ(inside.GetSubmap("b").status().code(), absl::StatusCode::kNotFound);
        return inside.InsertEdge(MakeEdge("a", "c", "odometry")).status();
      }));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(deleted.edges, 2u);
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].from_submap_id, "a");
  EXPECT_EQ(edges[0].to_submap_id, "c");
}

TEST_P(DeletePinsJobsTest, AFailingRelinkRollsTheWholeDeleteBack) {
  Insert("a", "r1");
  const uint64_t job = Insert("b", "r1", /*queue_job=*/true).job.job_id;
  Insert("c", "r1");
  const int64_t a_b = AddEdge("a", "b", "odometry");
  AddEdge("b", "c", "odometry");
  ASSERT_STATUS_OK(db().PinAnchor("b"));
  const absl::StatusOr<AtlasDb::Deleted> failed =
      db().DeleteSubmap("b", [](AtlasDb& inside) -> absl::Status {
        // Its own write succeeds first, then the callback fails: both must be undone.
        const absl::Status inserted = inside.InsertEdge(MakeEdge("a", "c", "odometry")).status();
        if (!inserted.ok()) return inserted;
        return inside.InsertEdge(MakeEdge("a", "ghost", "odometry")).status();
      });
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(failed.status().message(), HasSubstr("delete submap 'b': relink"));
  EXPECT_THAT(failed.status().message(), HasSubstr("'ghost'"));

  ASSERT_STATUS_OK(db().GetSubmap("b").status());
  ASSERT_STATUS_OK(db().GetSubmapBlob("b").status());
  ASSERT_STATUS_OK(db().GetJob(job).status());
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db().ListEdges());
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].edge_id, a_b);
  ASSERT_OK_AND_ASSIGN(const std::vector<AtlasDb::AnchorPin> pins, db().ListAnchorPins());
  ASSERT_EQ(pins.size(), 1u);
  EXPECT_EQ(pins[0].submap_id, "b");
  // The connection is usable afterwards: no transaction or savepoint was left open.
  ASSERT_STATUS_OK(db().DeleteSubmap("b").status());
  EXPECT_EQ(Insert("b", "r1").submap.version, 2u);
}

TEST_P(DeletePinsJobsTest, AnchorPinsAreOrderedByPinAndGoWithTheirSubmap) {
  Insert("a", "r1");
  Insert("b", "r1");
  Insert("c", "r1");
  ASSERT_STATUS_OK(db().PinAnchor("b"));
  ASSERT_STATUS_OK(db().PinAnchor("a"));
  ASSERT_STATUS_OK(db().PinAnchor("c"));
  ASSERT_STATUS_OK(db().PinAnchor("b"));  // pinned again: now the latest
  ASSERT_OK_AND_ASSIGN(std::vector<AtlasDb::AnchorPin> pins, db().ListAnchorPins());
  ASSERT_EQ(pins.size(), 3u);
  EXPECT_EQ(pins[0].submap_id, "a");
  EXPECT_EQ(pins[1].submap_id, "c");
  EXPECT_EQ(pins[2].submap_id, "b");
  EXPECT_GT(pins[0].pinned_unix_ms, 1'600'000'000'000);
  EXPECT_LE(pins[0].pinned_unix_ms, pins[2].pinned_unix_ms);

  ASSERT_STATUS_OK(db().DeleteSubmap("c").status());
  ASSERT_OK_AND_ASSIGN(pins, db().ListAnchorPins());
  ASSERT_EQ(pins.size(), 2u);
  EXPECT_EQ(pins[0].submap_id, "a");
  EXPECT_EQ(pins[1].submap_id, "b");
  Insert("c", "r1");  // a new upload of the id is not pinned
  ASSERT_OK_AND_ASSIGN(pins, db().ListAnchorPins());
  EXPECT_EQ(pins.size(), 2u);

  const absl::Status unknown = db().PinAnchor("ghost");
  EXPECT_EQ(unknown.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.message(), HasSubstr("'ghost'"));
}

TEST_P(DeletePinsJobsTest, InsertJobQueuesTheLatestVersionWithItsKind) {
  const JobRecord upload = Insert("a", "r1", /*queue_job=*/true).job;
  EXPECT_EQ(upload.kind, JobKind::kUpload);
  Insert("a", "r1");
  ASSERT_OK_AND_ASSIGN(const JobRecord realign, db().InsertJob("a", JobKind::kRealign));
  EXPECT_GT(realign.job_id, upload.job_id);
  EXPECT_EQ(realign.kind, JobKind::kRealign);
  EXPECT_EQ(realign.version, 2u);
  EXPECT_EQ(realign.state, JobState::kQueued);
  ASSERT_OK_AND_ASSIGN(const JobRecord manual_upload, db().InsertJob("a", JobKind::kUpload));

  ASSERT_OK_AND_ASSIGN(const JobRecord got_upload, db().GetJob(upload.job_id));
  EXPECT_EQ(got_upload.kind, JobKind::kUpload);
  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> jobs, db().ListJobs(false));
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs[1].kind, JobKind::kRealign);
  EXPECT_EQ(jobs[1].version, 2u);
  EXPECT_EQ(jobs[2].job_id, manual_upload.job_id);
  EXPECT_EQ(jobs[2].kind, JobKind::kUpload);

  const absl::StatusOr<JobRecord> unknown = db().InsertJob("ghost", JobKind::kRealign);
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(unknown.status().message(), HasSubstr("'ghost'"));
  EXPECT_EQ(db().InsertJob("a", static_cast<JobKind>(7)).status().code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.jobs_queued, 3u);
}

}  // namespace
}  // namespace atlas::storage
