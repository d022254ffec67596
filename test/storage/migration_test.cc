// Schema migration from version 1: a database written by the first release (built here by
// running its migration script by hand and filling it with plain SQL) opens, migrates to the
// current schema, and keeps every row, id and reference.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "codec.h"
#include "migrations.h"
#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::MakeEdge;
using testing_util::MakeSubmap;
using testing_util::OpenFile;
using testing_util::RawDb;
using testing_util::ScopedTempDir;

// An SQL blob literal, x'...'.
std::string BlobLiteral(const std::string& bytes) {
  std::string literal = "x'";
  for (const char byte : bytes) {
    char hex[3];
    std::snprintf(hex, sizeof(hex), "%02x", static_cast<unsigned char>(byte));
    literal += hex;
  }
  return literal + "'";
}

Eigen::Matrix4d SampleTransform() {
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  transform(0, 3) = 2.5;
  transform(1, 3) = -1.0 / 3.0;
  return transform;
}

// Schema 1 with robot r1; submaps a (v1, v2) and b (v1); edges 1: a -> b (scores), 2: b -> a
// (rejected, a score), 3: deleted again (so the AUTOINCREMENT counter is ahead of the ids); a
// queued job for a v2.
void WriteVersion1Database(const std::string& path) {
  RawDb raw(path);
  ASSERT_TRUE(raw.ok());
  ASSERT_EQ(raw.Exec(std::string("PRAGMA foreign_keys = ON; BEGIN;") +
                     internal::kMigrations[0].sql + "COMMIT;"),
            "");
  ASSERT_EQ(raw.QueryInt("PRAGMA user_version"), 1);
  const std::string hint = BlobLiteral(internal::EncodeMatrix4d(Eigen::Matrix4d::Identity()));
  const std::string transform = BlobLiteral(internal::EncodeMatrix4d(SampleTransform()));
  std::string sql = "INSERT INTO robots VALUES ('r1', 100);";
  for (const auto& [id, version] : {std::pair{"a", 1}, {"a", 2}, {"b", 1}}) {
    const std::string key = std::string("'") + id + "', " + std::to_string(version);
    sql += "INSERT INTO submaps VALUES (" + key +
           ", 'r1', 1, 0.05, 10, 4, -1, -1, -1, 1, 1, 1, 100, 0, '', " + hint + ");";
    sql += "INSERT INTO submap_blobs VALUES (" + key + ", x'01020304');";
  }
  for (const char* ends : {"'a', 'b'", "'b', 'a'", "'a', 'b'"}) {
    sql += std::string(
               "INSERT INTO edges (from_submap_id, to_submap_id, transform, method, "
               "status, created_ms) VALUES (") +
           ends + ", " + transform + ", 'align/fpfh', 1, 200);";
  }
  sql +=
      "UPDATE edges SET status = 2 WHERE edge_id = 2;"
      "INSERT INTO edge_scores VALUES (1, 'fitness', 4607182418800017408);"  // 1.0
      "INSERT INTO edge_scores VALUES (1, 'rmse', 4611686018427387904);"     // 2.0
      "INSERT INTO edge_scores VALUES (2, 'fitness', 0);"
      "DELETE FROM edges WHERE edge_id = 3;"
      "INSERT INTO jobs (submap_id, version, state, stage, reason, created_ms, updated_ms) "
      "VALUES ('a', 2, 1, '', '', 300, 300);";
  ASSERT_EQ(raw.Exec(sql), "");
}

TEST(storage_MigrationTest, Version1DatabaseMigratesKeepingEveryRowAndId) {
  ScopedTempDir dir;
  const std::string path = dir.File("v1.db");
  WriteVersion1Database(path);
  if (HasFatalFailure()) return;
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  EXPECT_EQ(db->SchemaVersion(), AtlasDb::kSchemaVersion);  // every step ran

  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db->ListEdges());
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_EQ(edges[0].edge_id, 1);
  EXPECT_EQ(edges[0].from_submap_id, "a");
  EXPECT_EQ(edges[0].from_version, 2u);  // the latest versions of the ends
  EXPECT_EQ(edges[0].to_version, 1u);
  EXPECT_EQ(edges[0].T_from_to, SampleTransform());
  EXPECT_EQ(edges[0].scores, (std::map<std::string, double>{{"fitness", 1.0}, {"rmse", 2.0}}));
  EXPECT_EQ(edges[0].information, Information6d::Zero());
  EXPECT_EQ(edges[0].status, EdgeStatus::kAccepted);
  EXPECT_FALSE(edges[0].pinned);
  EXPECT_EQ(edges[0].superseded_by, 0);
  EXPECT_EQ(edges[0].created_unix_ms, 200);
  EXPECT_EQ(edges[1].edge_id, 2);
  EXPECT_EQ(edges[1].status, EdgeStatus::kRejected);
  EXPECT_EQ(edges[1].from_version, 1u);
  EXPECT_EQ(edges[1].to_version, 2u);

  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> jobs, db->ListJobs(false));
  ASSERT_EQ(jobs.size(), 1u);
  EXPECT_EQ(jobs[0].kind, JobKind::kUpload);
  EXPECT_EQ(jobs[0].version, 2u);

  // Edge ids deleted before the migration stay unused; the new statuses are accepted.
  EdgeRecord unverified = MakeEdge("b", "a", "relative");
  unverified.status = EdgeStatus::kUnverified;
  ASSERT_OK_AND_ASSIGN(const EdgeRecord added, db->InsertEdge(unverified));
  EXPECT_EQ(added.edge_id, 4);
  // Version numbering continues from the stored versions, and past a delete.
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted a3,
                       db->InsertSubmapVersion(MakeSubmap("a", "r1"), "v3", false));
  EXPECT_EQ(a3.submap.version, 3u);
  ASSERT_STATUS_OK(db->DeleteSubmap("b").status());
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted b2,
                       db->InsertSubmapVersion(MakeSubmap("b", "r1"), "b2", false));
  EXPECT_EQ(b2.submap.version, 2u);

  RawDb raw(path);
  // The scores of the deleted edges went with them: the rebuilt edges table is still the
  // parent of edge_scores, and foreign keys are on again after the migration.
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM edge_scores"), 0);
  EXPECT_EQ(raw.QueryText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.QueryText("PRAGMA foreign_key_check"), "<no row>");
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM sqlite_schema WHERE name = 'edges_v2'"), 0);
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM sqlite_schema WHERE type = 'index' AND name IN "
                         "('edges_by_from', 'edges_by_to')"),
            2);
}

TEST(storage_MigrationTest, AFailedMigrationLeavesTheVersion1DatabaseAsItWas) {
  ScopedTempDir dir;
  const std::string path = dir.File("v1.db");
  WriteVersion1Database(path);
  if (HasFatalFailure()) return;
  {
    RawDb raw(path);  // a table in the way of migration 2
    ASSERT_EQ(raw.Exec("CREATE TABLE anchor_pins (x INTEGER)"), "");
  }
  const absl::StatusOr<std::unique_ptr<AtlasDb>> refused = OpenFile(path);
  EXPECT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("migrate schema from version 1 to 2"));
  {
    RawDb raw(path);
    EXPECT_EQ(raw.QueryInt("PRAGMA user_version"), 1);
    EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM edges"), 2);
    EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM edge_scores"), 3);
    EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM pragma_table_info('edges') "
                           "WHERE name = 'from_version'"),
              0);
    ASSERT_EQ(raw.Exec("DROP TABLE anchor_pins"), "");
  }
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db->ListEdges());
  EXPECT_EQ(edges.size(), 2u);
}

}  // namespace
}  // namespace atlas::storage
