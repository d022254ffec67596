// Files, not rows: schema versions, WAL, atomicity of a failed write, recovery after a process
// dies without closing, and several AtlasDb instances on one file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::MakeSubmap;
using testing_util::OpenFile;
using testing_util::PatternedBytes;
using testing_util::RawDb;
using testing_util::ScopedTempDir;

TEST(storage_SchemaTest, NewDatabaseGetsTheCurrentSchemaVersion) {
  AtlasDb::Params memory;
  memory.path = ":memory:";
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> in_memory, AtlasDb::Open(memory));
  EXPECT_EQ(in_memory->SchemaVersion(), AtlasDb::kSchemaVersion);

  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  {
    ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
    EXPECT_EQ(db->SchemaVersion(), AtlasDb::kSchemaVersion);
  }
  RawDb raw(path);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw.QueryInt("PRAGMA user_version"), AtlasDb::kSchemaVersion);
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM sqlite_schema WHERE type = 'table' AND name IN "
                         "('robots', 'submaps', 'submap_blobs', 'edges', 'edge_scores', 'jobs', "
                         "'anchor_pins', 'submap_last_versions')"),
            8);
  EXPECT_EQ(raw.QueryText("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.QueryText("PRAGMA foreign_key_check"), "<no row>");
}

TEST(storage_SchemaTest, ReopeningKeepsSchemaAndData) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  {
    ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
    ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "bytes", true).status());
  }
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  EXPECT_EQ(db->SchemaVersion(), AtlasDb::kSchemaVersion);
  ASSERT_OK_AND_ASSIGN(const std::string blob, db->GetSubmapBlob("a"));
  EXPECT_EQ(blob, "bytes");
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted second,
                       db->InsertSubmapVersion(MakeSubmap("a", "r1"), "more", false));
  EXPECT_EQ(second.submap.version, 2u);
}

TEST(storage_SchemaTest, NewerSchemaIsRefusedAndLeftUntouched) {
  ScopedTempDir dir;
  const std::string path = dir.File("future.db");
  {
    RawDb raw(path);
    ASSERT_TRUE(raw.ok());
    ASSERT_EQ(raw.Exec("CREATE TABLE from_the_future (x INTEGER); PRAGMA user_version = " +
                       std::to_string(AtlasDb::kSchemaVersion + 1)),
              "");
  }
  const absl::StatusOr<std::unique_ptr<AtlasDb>> opened = OpenFile(path);
  EXPECT_EQ(opened.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(opened.status().message(),
              HasSubstr("version " + std::to_string(AtlasDb::kSchemaVersion + 1)));
  RawDb raw(path);
  EXPECT_EQ(raw.QueryInt("PRAGMA user_version"), AtlasDb::kSchemaVersion + 1);
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM sqlite_schema WHERE name = 'submaps'"), 0);
}

TEST(storage_SchemaTest, AFileThatIsNotADatabaseIsRefused) {
  ScopedTempDir dir;
  const std::string path = dir.File("garbage.db");
  {
    std::ofstream out(path, std::ios::binary);
    out << PatternedBytes(8192, 3);
  }
  const absl::StatusOr<std::unique_ptr<AtlasDb>> opened = OpenFile(path);
  EXPECT_EQ(opened.status().code(), absl::StatusCode::kDataLoss) << opened.status();
  EXPECT_THAT(opened.status().message(), HasSubstr(path));
}

TEST(storage_SchemaTest, AnUnopenablePathIsAnErrorNamingIt) {
  ScopedTempDir dir;
  const std::string path = dir.File("no/such/dir/atlas.db");
  const absl::StatusOr<std::unique_ptr<AtlasDb>> opened = OpenFile(path);
  EXPECT_FALSE(opened.ok());
  EXPECT_THAT(opened.status().message(), HasSubstr(path));
  AtlasDb::Params empty;
  EXPECT_EQ(AtlasDb::Open(empty).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(storage_WalTest, FileDatabaseIsInWalMode) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "bytes", false).status());
  EXPECT_TRUE(std::filesystem::exists(path + "-wal"));
  RawDb raw(path);  // reading journal_mode does not change it
  EXPECT_EQ(raw.QueryText("PRAGMA journal_mode"), "wal");
}

// A write that fails halfway must leave no trace. The trigger (planted through a second
// connection) makes the job insert, the last write of InsertSubmapVersion, fail after the
// robot, the submap row and the blob were written.
TEST(storage_AtomicityTest, InsertFailingAtItsLastWriteStoresNothing) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  RawDb raw(path);
  ASSERT_EQ(raw.Exec("CREATE TRIGGER fail_jobs BEFORE INSERT ON jobs "
                     "BEGIN SELECT RAISE(ABORT, 'injected job failure'); END"),
            "");

  const std::string blob = PatternedBytes(256 * 1024, 4);
  const absl::StatusOr<AtlasDb::Inserted> failed =
      db->InsertSubmapVersion(MakeSubmap("a", "r1"), blob, /*queue_job=*/true);
  ASSERT_FALSE(failed.ok());
  EXPECT_THAT(failed.status().message(), HasSubstr("queue job for submap 'a'"));
  EXPECT_THAT(failed.status().message(), HasSubstr("injected job failure"));

  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db->CountAll());
  EXPECT_EQ(counts.robots, 0u);
  EXPECT_EQ(counts.versions, 0u);
  EXPECT_EQ(counts.jobs_active, 0u);
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM submap_blobs"), 0);
  EXPECT_EQ(db->GetSubmap("a").status().code(), absl::StatusCode::kNotFound);

  // Without a job the same insert succeeds, at version 1: the failed one burned nothing.
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted stored,
                       db->InsertSubmapVersion(MakeSubmap("a", "r1"), blob, false));
  EXPECT_EQ(stored.submap.version, 1u);
  // A failing second version leaves the first as the latest.
  EXPECT_FALSE(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "v2", true).ok());
  ASSERT_OK_AND_ASSIGN(const SubmapRecord latest, db->GetSubmap("a"));
  EXPECT_EQ(latest.version, 1u);
  ASSERT_OK_AND_ASSIGN(const std::string latest_blob, db->GetSubmapBlob("a"));
  EXPECT_TRUE(latest_blob == blob);

  ASSERT_EQ(raw.Exec("DROP TRIGGER fail_jobs"), "");
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted with_job,
                       db->InsertSubmapVersion(MakeSubmap("a", "r1"), "v2", true));
  EXPECT_EQ(with_job.submap.version, 2u);
  EXPECT_GT(with_job.job.job_id, 0u);
}

// The edge insert's scores are written after the edge row; a failing score leaves no edge.
TEST(storage_AtomicityTest, EdgeFailingAtItsScoresStoresNothing) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "x", false).status());
  ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("b", "r1"), "y", false).status());
  RawDb raw(path);
  ASSERT_EQ(raw.Exec("CREATE TRIGGER fail_scores BEFORE INSERT ON edge_scores "
                     "WHEN NEW.name = 'poison' BEGIN SELECT RAISE(ABORT, 'injected'); END"),
            "");
  EdgeRecord edge;
  edge.from_submap_id = "a";
  edge.to_submap_id = "b";
  edge.method = "align/test";
  edge.scores = {{"fitness", 0.5}, {"poison", 1.0}};  // std::map order: fitness first
  EXPECT_FALSE(db->InsertEdge(edge).ok());
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM edges"), 0);
  EXPECT_EQ(raw.QueryInt("SELECT COUNT(*) FROM edge_scores"), 0);
}

enum class ChildDeath { kExitWithoutClose, kSigkill };
void PrintTo(ChildDeath death, std::ostream* out) {
  *out << (death == ChildDeath::kSigkill ? "Sigkill" : "ExitNoClose");
}

class UncleanCloseTest : public ::testing::TestWithParam<ChildDeath> {};
INSTANTIATE_TEST_SUITE_P(storage, UncleanCloseTest,
                         ::testing::Values(ChildDeath::kExitWithoutClose, ChildDeath::kSigkill),
                         [](const ::testing::TestParamInfo<ChildDeath>& info) {
                           return info.param == ChildDeath::kSigkill ? std::string("Sigkill")
                                                                     : std::string("ExitNoClose");
                         });

// The child writes and dies without closing the database (no destructor, no checkpoint), as a
// crashed or killed atlasd would. Everything it committed must be there on re-open, recovered
// from the -wal file, and its unfinished jobs must come back from RequeueUnfinishedJobs.
TEST_P(UncleanCloseTest, ReopenFindsEverythingCommitted) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string big_blob = PatternedBytes(1024 * 1024 + 3, 5);
  const ChildDeath death = GetParam();

  const pid_t child = fork();
  ASSERT_GE(child, 0) << "fork failed";
  if (child == 0) {
    // No gtest assertions here: report by exit code. The AtlasDb is deliberately leaked.
    absl::StatusOr<std::unique_ptr<AtlasDb>> opened = OpenFile(path);
    if (!opened.ok()) _exit(10);
    AtlasDb* db = opened->release();
    if (!db->InsertSubmapVersion(MakeSubmap("a", "r1", 100), big_blob, true).ok()) _exit(11);
    absl::StatusOr<AtlasDb::Inserted> b =
        db->InsertSubmapVersion(MakeSubmap("b", "r2", 200), "small", true);
    if (!b.ok()) _exit(12);
    if (!db->InsertSubmapVersion(MakeSubmap("a", "r1", 300), "second", true).ok()) _exit(13);
    EdgeRecord edge;
    edge.from_submap_id = "a";
    edge.to_submap_id = "b";
    edge.method = "align/test";
    edge.scores = {{"fitness", 0.25}};
    if (!db->InsertEdge(edge).ok()) _exit(14);
    // b's job was picked up by a worker when the process died.
    if (!db->UpdateJob(b->job.job_id, JobState::kRunning, "refine", "").ok()) _exit(15);
    if (death == ChildDeath::kSigkill) kill(getpid(), SIGKILL);
    _exit(0);
  }
  int wait_status = 0;
  ASSERT_EQ(waitpid(child, &wait_status, 0), child);
  if (death == ChildDeath::kSigkill) {
    ASSERT_TRUE(WIFSIGNALED(wait_status)) << "child exit code " << WEXITSTATUS(wait_status);
    ASSERT_EQ(WTERMSIG(wait_status), SIGKILL);
  } else {
    ASSERT_TRUE(WIFEXITED(wait_status));
    ASSERT_EQ(WEXITSTATUS(wait_status), 0) << "child failed at step " << WEXITSTATUS(wait_status);
  }
  // Not checkpointed into the main file: the re-open has to recover the commits from the WAL.
  ASSERT_TRUE(std::filesystem::exists(path + "-wal"));
  EXPECT_GT(std::filesystem::file_size(path + "-wal"), 0u);

  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db->CountAll());
  EXPECT_EQ(counts.robots, 2u);
  EXPECT_EQ(counts.submaps, 2u);
  EXPECT_EQ(counts.versions, 3u);
  EXPECT_EQ(counts.edges, 1u);
  ASSERT_OK_AND_ASSIGN(const std::string blob_a1, db->GetSubmapBlob("a", 1));
  EXPECT_TRUE(blob_a1 == big_blob);
  ASSERT_OK_AND_ASSIGN(const SubmapRecord a, db->GetSubmap("a"));
  EXPECT_EQ(a.version, 2u);
  ASSERT_OK_AND_ASSIGN(const std::vector<EdgeRecord> edges, db->ListEdges());
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].scores.at("fitness"), 0.25);

  ASSERT_OK_AND_ASSIGN(const std::vector<JobRecord> requeued, db->RequeueUnfinishedJobs());
  ASSERT_EQ(requeued.size(), 3u);
  EXPECT_EQ(requeued[0].submap_id, "a");
  EXPECT_EQ(requeued[0].version, 1u);
  EXPECT_EQ(requeued[1].submap_id, "b");
  EXPECT_EQ(requeued[1].stage, "refine");
  EXPECT_EQ(requeued[2].submap_id, "a");
  EXPECT_EQ(requeued[2].version, 2u);
  for (const JobRecord& job : requeued) EXPECT_EQ(job.state, JobState::kQueued);
}

TEST(storage_SharedFileTest, TwoInstancesSeeEachOthersWrites) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> writer, OpenFile(path));
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> reader, OpenFile(path));

  const std::string blob = PatternedBytes(512 * 1024, 6);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted a,
                       writer->InsertSubmapVersion(MakeSubmap("a", "r1"), blob, true));
  ASSERT_OK_AND_ASSIGN(const std::string read_blob, reader->GetSubmapBlob("a"));
  EXPECT_TRUE(read_blob == blob);
  ASSERT_OK_AND_ASSIGN(const std::vector<SubmapRecord> listed, reader->ListLatestSubmaps());
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].submap_id, "a");

  // And the other way round: the second instance writes, the first reads.
  ASSERT_STATUS_OK(reader->InsertSubmapVersion(MakeSubmap("b", "r2"), "b", false).status());
  ASSERT_STATUS_OK(reader->UpdateJob(a.job.job_id, JobState::kDone, "validate", "ok"));
  ASSERT_OK_AND_ASSIGN(const SubmapRecord b, writer->GetSubmap("b"));
  EXPECT_EQ(b.robot_id, "r2");
  ASSERT_OK_AND_ASSIGN(const JobRecord job, writer->GetJob(a.job.job_id));
  EXPECT_EQ(job.state, JobState::kDone);
  // Version numbering is shared: the first instance continues after the second's write.
  ASSERT_STATUS_OK(reader->InsertSubmapVersion(MakeSubmap("a", "r1"), "a2", false).status());
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted a3,
                       writer->InsertSubmapVersion(MakeSubmap("a", "r1"), "a3", false));
  EXPECT_EQ(a3.submap.version, 3u);
}

// Two threads, each with its own instance on one file, writing at the same time: BEGIN
// IMMEDIATE plus the busy timeout serialise them; nothing fails and nothing is lost.
TEST(storage_SharedFileTest, ConcurrentWritersOnOneFileLoseNothing) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  constexpr int kPerThread = 25;
  absl::Status failures[2];
  uint32_t last_version[2] = {0, 0};
  auto work = [&](int thread) {
    absl::StatusOr<std::unique_ptr<AtlasDb>> opened = OpenFile(path);  // races the migration
    if (!opened.ok()) {
      failures[thread] = opened.status();
      return;
    }
    AtlasDb& db = **opened;
    for (int i = 0; i < kPerThread; ++i) {
      const std::string robot = "r" + std::to_string(thread);
      absl::StatusOr<AtlasDb::Inserted> own = db.InsertSubmapVersion(
          MakeSubmap(robot + "-" + std::to_string(i), robot), PatternedBytes(4096, i), true);
      // Both threads also add versions of one shared submap id.
      absl::StatusOr<AtlasDb::Inserted> shared =
          db.InsertSubmapVersion(MakeSubmap("shared", "r-shared"), "s", false);
      if (!own.ok() || !shared.ok()) {
        failures[thread] = own.ok() ? shared.status() : own.status();
        return;
      }
      last_version[thread] = shared->submap.version;
      if (!db.ListLatestSubmaps().ok()) {
        failures[thread] = absl::InternalError("list failed");
        return;
      }
    }
  };
  std::thread first(work, 0);
  std::thread second(work, 1);
  first.join();
  second.join();
  ASSERT_STATUS_OK(failures[0]);
  ASSERT_STATUS_OK(failures[1]);

  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db->CountAll());
  EXPECT_EQ(counts.submaps, 2u * kPerThread + 1);
  EXPECT_EQ(counts.versions, 4u * kPerThread);
  EXPECT_EQ(counts.jobs_queued, 2u * kPerThread);
  ASSERT_OK_AND_ASSIGN(const SubmapRecord shared, db->GetSubmap("shared"));
  EXPECT_EQ(shared.version, 2u * kPerThread);  // no version number given out twice
  EXPECT_EQ(std::max(last_version[0], last_version[1]), 2u * kPerThread);
}

}  // namespace
}  // namespace atlas::storage
