// Submap versions, blobs, robots and listing, on ":memory:" and on a file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;
using testing_util::MakeSubmap;
using testing_util::PatternedBytes;

class SubmapsTest : public AtlasDbTest {};
STORAGE_INSTANTIATE_ALL_BACKENDS(SubmapsTest);

TEST_P(SubmapsTest, VersionsAreNumberedPerSubmapFromOne) {
  EXPECT_EQ(Insert("a", "r1").submap.version, 1u);
  EXPECT_EQ(Insert("a", "r1").submap.version, 2u);
  EXPECT_EQ(Insert("b", "r1").submap.version, 1u);
  EXPECT_EQ(Insert("a", "r1").submap.version, 3u);

  ASSERT_OK_AND_ASSIGN(const SubmapRecord latest, db().GetSubmap("a"));
  EXPECT_EQ(latest.version, 3u);
  ASSERT_OK_AND_ASSIGN(const SubmapRecord second, db().GetSubmap("a", 2));
  EXPECT_EQ(second.version, 2u);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.submaps, 2u);
  EXPECT_EQ(counts.versions, 4u);
}

TEST_P(SubmapsTest, EveryFieldRoundTrips) {
  SubmapRecord submap = MakeSubmap("kitchen-3", "robot-7", 1'700'000'000'123);
  submap.version = 42;     // ignored: assigned by the database
  submap.byte_size = 999;  // ignored: the blob's size
  submap.format = OctreeFileFormat::kOt;
  submap.resolution = 0.1 / 3.0;
  submap.node_count = 5'000'000'000ull;
  submap.bounding_box.min = Eigen::Vector3d(-12.25, -0.125, -1.0 / 7.0);
  submap.bounding_box.max = Eigen::Vector3d(33.5, 18.0, 1e-9);
  submap.hint_kind = PoseHintKind::kRelative;
  submap.hint_reference_id = "hall-1";
  submap.hint_transform << 0.0, -1.0, 0.0, 1.5,  //
      1.0, 0.0, 0.0, -2.0 / 3.0,                 //
      0.0, 0.0, 1.0, 1e-12,                      //
      0.0, 0.0, 0.0, 1.0;
  const std::string blob = "abc";
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       db().InsertSubmapVersion(submap, blob, /*queue_job=*/false));
  EXPECT_EQ(inserted.submap.version, 1u);
  EXPECT_EQ(inserted.submap.byte_size, 3u);
  EXPECT_EQ(inserted.job.job_id, 0u);

  ASSERT_OK_AND_ASSIGN(const SubmapRecord got, db().GetSubmap("kitchen-3", 1));
  EXPECT_EQ(got.submap_id, "kitchen-3");
  EXPECT_EQ(got.robot_id, "robot-7");
  EXPECT_EQ(got.version, 1u);
  EXPECT_EQ(got.format, OctreeFileFormat::kOt);
  EXPECT_EQ(got.resolution, submap.resolution);
  EXPECT_EQ(got.node_count, 5'000'000'000ull);
  EXPECT_EQ(got.byte_size, 3u);
  EXPECT_EQ(got.bounding_box.min, submap.bounding_box.min);
  EXPECT_EQ(got.bounding_box.max, submap.bounding_box.max);
  EXPECT_EQ(got.uploaded_unix_ms, 1'700'000'000'123);
  EXPECT_EQ(got.hint_kind, PoseHintKind::kRelative);
  EXPECT_EQ(got.hint_reference_id, "hall-1");
  EXPECT_EQ(got.hint_transform, submap.hint_transform);  // exact, element by element
}

TEST_P(SubmapsTest, UploadTimeZeroMeansTimeOfInsert) {
  const AtlasDb::Inserted inserted = Insert("a", "r1", false, /*uploaded_unix_ms=*/0);
  EXPECT_GT(inserted.submap.uploaded_unix_ms, 1'600'000'000'000);  // after Sept 2020
  ASSERT_OK_AND_ASSIGN(const SubmapRecord got, db().GetSubmap("a"));
  EXPECT_EQ(got.uploaded_unix_ms, inserted.submap.uploaded_unix_ms);
}

TEST_P(SubmapsTest, UnknownIdOrVersionIsNotFoundNamingIt) {
  Insert("a", "r1");
  const absl::StatusOr<SubmapRecord> missing = db().GetSubmap("nope");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("'nope'"));

  const absl::StatusOr<SubmapRecord> no_version = db().GetSubmap("a", 2);
  EXPECT_EQ(no_version.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(no_version.status().message(), HasSubstr("'a' version 2"));

  const absl::StatusOr<std::string> no_blob = db().GetSubmapBlob("nope");
  EXPECT_EQ(no_blob.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(no_blob.status().message(), HasSubstr("'nope'"));
}

TEST_P(SubmapsTest, BlobsRoundTripByteIdentical) {
  const std::string big = PatternedBytes(4 * 1024 * 1024 + 7, 1);  // 4 MiB and a bit
  const std::string other = PatternedBytes(3 * 1024 * 1024, 2);
  ASSERT_EQ(big.find('\0') == std::string::npos, false);  // embedded zeros are part of the test
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted first,
                       db().InsertSubmapVersion(MakeSubmap("a", "r1"), big, false));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted second,
                       db().InsertSubmapVersion(MakeSubmap("a", "r1"), other, false));
  EXPECT_EQ(first.submap.byte_size, big.size());
  EXPECT_EQ(second.submap.byte_size, other.size());

  ASSERT_OK_AND_ASSIGN(const std::string latest, db().GetSubmapBlob("a"));
  ASSERT_OK_AND_ASSIGN(const std::string v1, db().GetSubmapBlob("a", 1));
  ASSERT_OK_AND_ASSIGN(const std::string v2, db().GetSubmapBlob("a", 2));
  EXPECT_TRUE(v1 == big) << "version 1 blob differs (" << v1.size() << " bytes)";
  EXPECT_TRUE(v2 == other) << "version 2 blob differs (" << v2.size() << " bytes)";
  EXPECT_TRUE(latest == other);
  ASSERT_OK_AND_ASSIGN(const SubmapRecord record, db().GetSubmap("a", 1));
  EXPECT_EQ(record.byte_size, big.size());
}

TEST_P(SubmapsTest, StoredBlobBytesCountEveryVersionUntilDeleted) {
  ASSERT_OK_AND_ASSIGN(const uint64_t empty, db().StoredBlobBytes());
  EXPECT_EQ(empty, 0u);
  const std::string big = PatternedBytes(2 * 1024 * 1024 + 3, 1);  // beyond one page
  ASSERT_STATUS_OK(db().InsertSubmapVersion(MakeSubmap("a", "r1"), big, false).status());
  ASSERT_STATUS_OK(db().InsertSubmapVersion(MakeSubmap("a", "r1"), "12345", false).status());
  ASSERT_STATUS_OK(db().InsertSubmapVersion(MakeSubmap("b", "r2"), "xyz", false).status());
  ASSERT_OK_AND_ASSIGN(const uint64_t all, db().StoredBlobBytes());
  EXPECT_EQ(all, big.size() + 5 + 3);
  ASSERT_STATUS_OK(db().DeleteSubmap("a").status());
  ASSERT_OK_AND_ASSIGN(const uint64_t after_delete, db().StoredBlobBytes());
  EXPECT_EQ(after_delete, 3u);
}

TEST_P(SubmapsTest, EmptyBlobRoundTrips) {
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       db().InsertSubmapVersion(MakeSubmap("a", "r1"), "", false));
  EXPECT_EQ(inserted.submap.byte_size, 0u);
  ASSERT_OK_AND_ASSIGN(const std::string blob, db().GetSubmapBlob("a"));
  EXPECT_TRUE(blob.empty());
}

TEST_P(SubmapsTest, RobotsAreRegisteredOnceWithTheirFirstUpload) {
  Insert("a", "r1", false, 1000);
  Insert("b", "r2", false, 2000);
  Insert("c", "r1", false, 3000);
  Insert("a", "r1", false, 4000);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.robots, 2u);
  EXPECT_EQ(counts.submaps, 3u);
  EXPECT_EQ(counts.versions, 4u);
}

TEST_P(SubmapsTest, ListLatestIsOrderedByFirstUploadAndFiltersByRobot) {
  Insert("a", "r1", false, 100);
  Insert("b", "r1", false, 200);
  Insert("c", "r2", false, 150);
  Insert("a", "r1", false, 300);  // a's latest is v2, but a was first uploaded first

  ASSERT_OK_AND_ASSIGN(const std::vector<SubmapRecord> all, db().ListLatestSubmaps());
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].submap_id, "a");
  EXPECT_EQ(all[0].version, 2u);
  EXPECT_EQ(all[0].uploaded_unix_ms, 300);
  EXPECT_EQ(all[1].submap_id, "c");
  EXPECT_EQ(all[2].submap_id, "b");

  ASSERT_OK_AND_ASSIGN(const std::vector<SubmapRecord> of_r1, db().ListLatestSubmaps("r1"));
  ASSERT_EQ(of_r1.size(), 2u);
  EXPECT_EQ(of_r1[0].submap_id, "a");
  EXPECT_EQ(of_r1[1].submap_id, "b");
  ASSERT_OK_AND_ASSIGN(const std::vector<SubmapRecord> of_nobody, db().ListLatestSubmaps("nobody"));
  EXPECT_TRUE(of_nobody.empty());
}

TEST_P(SubmapsTest, ListLatestBreaksTimeTiesByInsertionOrder) {
  for (const char* id : {"z", "m", "a", "q"}) Insert(id, "r1", false, 500);
  ASSERT_OK_AND_ASSIGN(const std::vector<SubmapRecord> all, db().ListLatestSubmaps());
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].submap_id, "z");
  EXPECT_EQ(all[1].submap_id, "m");
  EXPECT_EQ(all[2].submap_id, "a");
  EXPECT_EQ(all[3].submap_id, "q");
}

TEST_P(SubmapsTest, SubmapIdOfAnotherRobotIsRefused) {
  Insert("a", "r1");
  const absl::StatusOr<AtlasDb::Inserted> stolen =
      db().InsertSubmapVersion(MakeSubmap("a", "r2"), "x", /*queue_job=*/true);
  EXPECT_EQ(stolen.status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(stolen.status().message(), HasSubstr("'r1'"));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.robots, 1u);  // r2 was not registered
  EXPECT_EQ(counts.versions, 1u);
  EXPECT_EQ(counts.jobs_active, 0u);
}

TEST_P(SubmapsTest, InvalidSubmapsAreRejectedAndNothingIsStored) {
  std::vector<SubmapRecord> bad;
  bad.push_back(MakeSubmap("", "r1"));
  bad.push_back(MakeSubmap("a", ""));
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().resolution = 0.0;
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().resolution = std::numeric_limits<double>::quiet_NaN();
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().bounding_box.max.y() = std::numeric_limits<double>::infinity();
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().format = static_cast<OctreeFileFormat>(9);
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().hint_kind = PoseHintKind::kRelative;  // without a reference id
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().hint_kind = static_cast<PoseHintKind>(5);
  bad.push_back(MakeSubmap("a", "r1"));
  bad.back().hint_transform(0, 3) = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < bad.size(); ++i) {
    const absl::StatusOr<AtlasDb::Inserted> inserted = db().InsertSubmapVersion(bad[i], "x", true);
    EXPECT_EQ(inserted.status().code(), absl::StatusCode::kInvalidArgument) << "case " << i;
  }
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db().CountAll());
  EXPECT_EQ(counts.robots, 0u);
  EXPECT_EQ(counts.versions, 0u);
  EXPECT_EQ(counts.jobs_active, 0u);
}

}  // namespace
}  // namespace atlas::storage
