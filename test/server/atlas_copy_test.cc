// `atlasd migrate` and the copy behind it: an SQLite atlas with every kind of row (versions,
// hints, edges superseded and pinned, anchor pins, a pose set with a suspect, active and finished
// jobs) copied into a PostgreSQL database of the test binary's own server and back into a fresh
// SQLite file, verified; a damaged copy and a non-empty destination are refused.
#include "atlas/server/atlas_copy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "atlas/server/migrate_command.h"
#include "atlas/storage/atlas_db.h"
#include "pg_test_server.h"

namespace atlas::server {
namespace {

using ::testing::HasSubstr;

storage::SubmapRecord Submap(const std::string& id, const std::string& robot, int64_t ms) {
  storage::SubmapRecord submap;
  submap.submap_id = id;
  submap.robot_id = robot;
  submap.resolution = 0.05;
  submap.node_count = 42;
  submap.bounding_box.min = Eigen::Vector3d(-1.0, -2.0, -0.5);
  submap.bounding_box.max = Eigen::Vector3d(3.0, 1.0 / 3.0, 2.0);
  submap.uploaded_unix_ms = ms;
  return submap;
}

storage::EdgeRecord Edge(const std::string& from, const std::string& to, const std::string& method,
                         storage::EdgeStatus status) {
  storage::EdgeRecord edge;
  edge.from_submap_id = from;
  edge.to_submap_id = to;
  edge.T_from_to(0, 3) = 1.5;
  edge.T_from_to(1, 3) = -0.1;
  edge.information = storage::Information6d::Identity() * 7.0;
  edge.method = method;
  edge.scores = {{"inliers", 0.75}, {"negative_zero", -0.0}};
  edge.status = status;
  edge.created_unix_ms = 1'700'000'000'000;
  return edge;
}

class AtlasCopyPostgresTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto server = test_pg::PgTestServer::Shared();
    ASSERT_TRUE(server.ok()) << server.status();
    auto url = (*server)->CreateDatabase();
    ASSERT_TRUE(url.ok()) << url.status();
    url_ = *url;
    std::string pattern = (std::filesystem::temp_directory_path() / "atlas_copy_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    ASSERT_NO_FATAL_FAILURE(FillSource(dir_ + "/source.db"));
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  static std::unique_ptr<storage::AtlasDb> Open(const std::string& path) {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{path});
    EXPECT_TRUE(db.ok()) << db.status();
    return db.ok() ? std::move(db).value() : nullptr;
  }

  void FillSource(const std::string& path) {
    source_path_ = path;
    std::unique_ptr<storage::AtlasDb> db = Open(path);
    ASSERT_NE(db, nullptr);
    std::string big(3u << 20, '\0');
    for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>((i * 131) >> 3);
    ASSERT_TRUE(db->InsertSubmapVersion(Submap("a", "r1", 1000), big, true).ok());
    ASSERT_TRUE(db->InsertSubmapVersion(Submap("b", "r2", 2000), "tree b", false).ok());
    storage::SubmapRecord relative = Submap("a", "r1", 3000);
    relative.hint_kind = storage::PoseHintKind::kRelative;
    relative.hint_reference_id = "b";
    relative.hint_transform(2, 3) = 0.25;
    ASSERT_TRUE(db->InsertSubmapVersion(relative, "tree a v2", true).ok());
    auto given = db->InsertEdge(Edge("a", "b", "relative", storage::EdgeStatus::kAccepted));
    ASSERT_TRUE(given.ok()) << given.status();
    auto refined = db->InsertEdge(Edge("a", "b", "refine/icp", storage::EdgeStatus::kAccepted));
    ASSERT_TRUE(refined.ok()) << refined.status();
    ASSERT_TRUE(
        db->SetEdgeStatus(given->edge_id, storage::EdgeStatus::kSuperseded, refined->edge_id).ok());
    ASSERT_TRUE(db->SetEdgePinned(refined->edge_id, true).ok());
    ASSERT_TRUE(db->PinAnchor("b").ok());
    ASSERT_TRUE(db->PinAnchor("a").ok());
    storage::PoseSet poses;
    poses.poses.push_back({"a", 2, "b", Eigen::Matrix4d::Identity(), 77});
    poses.poses.push_back({"b", 1, "b", Eigen::Matrix4d::Identity(), 77});
    poses.suspects.push_back({refined->edge_id, 2.5, 0.125});
    ASSERT_TRUE(db->StorePoseSet(poses).ok());
    auto jobs = db->ListJobs(false);
    ASSERT_TRUE(jobs.ok());
    ASSERT_TRUE(db->UpdateJob(jobs->front().job_id, storage::JobState::kDone, "done", "ok").ok());
  }

  int Migrate(const std::string& from, const std::string& to, std::string* out, std::string* err) {
    const char* argv[] = {"atlasd", "migrate", "--from", from.c_str(), "--to", to.c_str()};
    std::ostringstream out_stream, err_stream;
    const int code = RunMigrateCommand(6, argv, out_stream, err_stream);
    *out = out_stream.str();
    *err = err_stream.str();
    return code;
  }

  std::string url_;
  std::string dir_;
  std::string source_path_;
};

TEST_F(AtlasCopyPostgresTest, MigrateToPostgresCopiesEverythingAndVerifiesIt) {
  std::string out, err;
  ASSERT_EQ(Migrate(source_path_, url_, &out, &err), 0) << err;
  EXPECT_THAT(out, HasSubstr("copied 2 robots, 2 submaps (3 versions"));
  EXPECT_THAT(out, HasSubstr("2 edges, 2 anchor pins, 2 optimised poses; 1 active jobs queued "
                             "again, 1 finished jobs not copied"));
  std::unique_ptr<storage::AtlasDb> copy = Open(url_);
  ASSERT_NE(copy, nullptr);
  auto edges = copy->ListEdges();
  ASSERT_TRUE(edges.ok());
  ASSERT_EQ(edges->size(), 2u);
  EXPECT_EQ((*edges)[0].status, storage::EdgeStatus::kSuperseded);
  EXPECT_EQ((*edges)[0].superseded_by, (*edges)[1].edge_id);
  EXPECT_TRUE((*edges)[1].pinned);
  EXPECT_TRUE(std::signbit((*edges)[1].scores.at("negative_zero")));
  auto pins = copy->ListAnchorPins();
  ASSERT_TRUE(pins.ok());
  ASSERT_EQ(pins->size(), 2u);
  EXPECT_EQ((*pins)[1].submap_id, "a");  // the latest pin wins, in the copy too
  auto poses = copy->NewestPoseSet();
  ASSERT_TRUE(poses.ok());
  ASSERT_EQ(poses->suspects.size(), 1u);
  EXPECT_EQ(poses->suspects[0].edge_id, (*edges)[1].edge_id);
  auto hint = copy->GetSubmap("a", 2);
  ASSERT_TRUE(hint.ok());
  EXPECT_EQ(hint->hint_reference_id, "b");
  EXPECT_EQ(hint->hint_transform(2, 3), 0.25);

  // Back into a fresh SQLite file: the same atlas again.
  ASSERT_EQ(Migrate(url_, dir_ + "/back.db", &out, &err), 0) << err;
  std::unique_ptr<storage::AtlasDb> source = Open(source_path_);
  std::unique_ptr<storage::AtlasDb> back = Open(dir_ + "/back.db");
  ASSERT_NE(back, nullptr);
  auto blob = back->GetSubmapBlob("a", 1);
  auto original = source->GetSubmapBlob("a", 1);
  ASSERT_TRUE(blob.ok() && original.ok());
  EXPECT_TRUE(*blob == *original);
}

TEST_F(AtlasCopyPostgresTest, ANonEmptyDestinationIsRefused) {
  std::string out, err;
  ASSERT_EQ(Migrate(source_path_, url_, &out, &err), 0) << err;
  EXPECT_EQ(Migrate(source_path_, url_, &out, &err), 1);
  EXPECT_THAT(err, HasSubstr("copy into an empty database"));
}

TEST_F(AtlasCopyPostgresTest, ADamagedCopyFailsVerificationNamingWhatDiffers) {
  std::unique_ptr<storage::AtlasDb> source = Open(source_path_);
  std::unique_ptr<storage::AtlasDb> dest = Open(url_);
  ASSERT_NE(dest, nullptr);
  auto report = CopyAtlas(*source, *dest);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_TRUE(VerifyAtlasCopy(*source, *dest, report->edge_ids).ok());
  auto changed = test_pg::PgTestServer::Query(
      url_,
      "UPDATE submap_blob_chunks SET bytes = overlay(bytes placing '\\x00'::bytea from 5) "
      "WHERE submap_id = 'a' AND version = 1 AND chunk_index = 2");
  ASSERT_TRUE(changed.ok()) << changed.status();
  const absl::Status verified = VerifyAtlasCopy(*source, *dest, report->edge_ids);
  EXPECT_EQ(verified.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(verified.message(), HasSubstr("submap 'a' v1: the blob's SHA-256 differs"));
}

TEST_F(AtlasCopyPostgresTest, APasswordInEitherUrlIsRefusedBeforeAnythingOpens) {
  std::string out, err;
  EXPECT_EQ(Migrate(source_path_, "postgresql://u:secret@127.0.0.1:1/x", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("PGPASSWORD"));
  EXPECT_THAT(err, ::testing::Not(HasSubstr("secret")));
}

}  // namespace
}  // namespace atlas::server
