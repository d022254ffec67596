// AtlasDb::Backup: an online copy while another connection writes, and its refusals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::MakeEdge;
using testing_util::MakeSubmap;
using testing_util::OpenFile;
using testing_util::PatternedBytes;
using testing_util::RawDb;
using testing_util::ScopedTempDir;

std::string SubmapId(int i) { return "s" + std::to_string(i); }
std::string BlobOf(int i) { return PatternedBytes(16 * 1024 + static_cast<size_t>(i), i); }

// Stores submap i (with its blob, a job, and an edge to submap i - 1) in one transaction each.
void WriteSubmap(AtlasDb& db, int i) {
  const absl::StatusOr<AtlasDb::Inserted> inserted =
      db.InsertSubmapVersion(MakeSubmap(SubmapId(i), "writer"), BlobOf(i), /*queue_job=*/true);
  ASSERT_TRUE(inserted.ok()) << inserted.status();
  if (i > 0) ASSERT_STATUS_OK(db.InsertEdge(MakeEdge(SubmapId(i), SubmapId(i - 1))).status());
}

struct CopyContents {
  size_t submaps = 0;
  uint64_t edges = 0;
};

// The copy holds submaps 0 .. k-1 for some k >= at_least, each with its blob and job: a
// consistent snapshot of the writer's sequence. Its edges join consecutive submaps (the last
// submap's edge is a transaction of its own, so a snapshot may fall between the two).
CopyContents CheckCopyIsAPrefix(const std::string& path, size_t at_least) {
  {
    RawDb raw(path);
    EXPECT_EQ(raw.QueryText("PRAGMA integrity_check"), "ok");
    EXPECT_EQ(raw.QueryText("PRAGMA journal_mode"), "delete");  // one self-contained file
  }
  absl::StatusOr<std::unique_ptr<AtlasDb>> copy = OpenFile(path);
  EXPECT_TRUE(copy.ok()) << copy.status();
  if (!copy.ok()) return {};
  const absl::StatusOr<std::vector<SubmapRecord>> submaps = (*copy)->ListLatestSubmaps();
  const absl::StatusOr<std::vector<EdgeRecord>> edges = (*copy)->ListEdges();
  const absl::StatusOr<AtlasDb::Counts> counts = (*copy)->CountAll();
  EXPECT_TRUE(submaps.ok() && edges.ok() && counts.ok());
  if (!submaps.ok() || !edges.ok() || !counts.ok()) return {};
  EXPECT_GE(submaps->size(), at_least);
  for (size_t i = 0; i < submaps->size(); ++i) {
    const std::string id = SubmapId(static_cast<int>(i));
    EXPECT_EQ((*submaps)[i].submap_id, id);
    const absl::StatusOr<std::string> blob = (*copy)->GetSubmapBlob(id);
    EXPECT_TRUE(blob.ok() && *blob == BlobOf(static_cast<int>(i))) << id;
  }
  EXPECT_EQ(counts->jobs_queued, submaps->size());
  for (size_t i = 0; i < edges->size(); ++i) {
    EXPECT_EQ((*edges)[i].from_submap_id, SubmapId(static_cast<int>(i + 1)));
    EXPECT_EQ((*edges)[i].to_submap_id, SubmapId(static_cast<int>(i)));
  }
  EXPECT_LE(edges->size() + 1, std::max<size_t>(submaps->size(), 1));
  EXPECT_GE(edges->size() + 2, submaps->size());
  return {submaps->size(), edges->size()};
}

TEST(storage_BackupTest, CopyWhileAnotherConnectionWritesHoldsEveryCommittedRow) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  constexpr int kBefore = 40;
  constexpr int kDuring = 200;
  for (int i = 0; i < kBefore; ++i) WriteSubmap(*db, i);

  std::atomic<bool> backing_up{false};
  std::thread writer([&] {
    absl::StatusOr<std::unique_ptr<AtlasDb>> other = OpenFile(path);
    ASSERT_TRUE(other.ok()) << other.status();
    // Bounded: the writes start once the backup is under way, and stop after kDuring.
    for (int spins = 0; !backing_up.load() && spins < 100000; ++spins) std::this_thread::yield();
    for (int i = kBefore; i < kBefore + kDuring; ++i) {
      WriteSubmap(**other, i);
    }
  });
  AtlasDb::BackupParams params;
  params.pages_per_step = 8;  // many small steps, so the writes land between them
  params.max_restarts = 3;
  backing_up.store(true);
  const absl::StatusOr<AtlasDb::BackupReport> report = db->Backup(backup_path, params);
  writer.join();
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_GT(report->pages, 0u);
  EXPECT_EQ(report->bytes, std::filesystem::file_size(backup_path));
  EXPECT_FALSE(std::filesystem::exists(backup_path + ".tmp"));
  const size_t copied = CheckCopyIsAPrefix(backup_path, kBefore).submaps;
  // How the copy and the writes interleaved on this run (in the test's XML output).
  RecordProperty("submaps_copied", static_cast<int>(copied));
  RecordProperty("restarts", report->restarts);
  RecordProperty("finished_from_one_snapshot", report->finished_from_one_snapshot ? 1 : 0);

  // A second backup over the first, now that the writer is done, holds everything.
  ASSERT_OK_AND_ASSIGN(const AtlasDb::BackupReport again, db->Backup(backup_path));
  EXPECT_EQ(again.restarts, 0);
  const CopyContents all = CheckCopyIsAPrefix(backup_path, kBefore + kDuring);
  EXPECT_EQ(all.submaps, static_cast<size_t>(kBefore + kDuring));
  EXPECT_EQ(all.edges, static_cast<uint64_t>(kBefore + kDuring - 1));
}

// A backup process killed halfway leaves the previous copy and the database as they were, and
// the next backup clears what it left.
TEST(storage_BackupTest, ABackupKilledHalfwayLeavesTheOldCopyAndTheDatabaseIntact) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  for (int i = 0; i < 20; ++i) WriteSubmap(*db, i);
  ASSERT_STATUS_OK(db->Backup(backup_path).status());
  for (int i = 20; i < 60; ++i) WriteSubmap(*db, i);

  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // A page per step and a long pause: the copy of about 250 pages would take seconds.
    absl::StatusOr<std::unique_ptr<AtlasDb>> own = OpenFile(path);
    if (!own.ok()) _exit(2);
    AtlasDb::BackupParams slow;
    slow.pages_per_step = 1;
    slow.pause_ms = 20;
    _exit((*own)->Backup(backup_path, slow).ok() ? 0 : 3);
  }
  const std::string tmp_path = backup_path + ".tmp";
  for (int waited = 0; waited < 1000 && !std::filesystem::exists(tmp_path); ++waited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(std::filesystem::exists(tmp_path));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // some pages into the copy
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child finished before it was killed: " << status;

  EXPECT_EQ(CheckCopyIsAPrefix(backup_path, 20).submaps, 20u);
  {
    RawDb raw(path);
    EXPECT_EQ(raw.QueryText("PRAGMA integrity_check"), "ok");
  }
  ASSERT_STATUS_OK(db->Backup(backup_path).status());
  EXPECT_FALSE(std::filesystem::exists(tmp_path));
  EXPECT_EQ(CheckCopyIsAPrefix(backup_path, 60).submaps, 60u);
}

TEST(storage_BackupTest, AStaleTempFileAndOldDestinationAreReplaced) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  WriteSubmap(*db, 0);
  {
    std::ofstream stale(backup_path + ".tmp", std::ios::binary);
    stale << PatternedBytes(4096, 1);  // a backup that died halfway
    std::ofstream old(backup_path, std::ios::binary);
    old << "not a database";
    std::ofstream old_wal(backup_path + "-wal", std::ios::binary);
    old_wal << PatternedBytes(4096, 2);
  }
  ASSERT_STATUS_OK(db->Backup(backup_path).status());
  EXPECT_FALSE(std::filesystem::exists(backup_path + "-wal"));
  EXPECT_EQ(CheckCopyIsAPrefix(backup_path, 1).submaps, 1u);
}

TEST(storage_BackupTest, BadDestinationsAreRefusedAndTheDatabaseIsUntouched) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  WriteSubmap(*db, 0);

  const absl::StatusOr<AtlasDb::BackupReport> onto_itself = db->Backup(path);
  EXPECT_EQ(onto_itself.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(onto_itself.status().message(), HasSubstr("live database"));
  EXPECT_EQ(db->Backup(dir.path() + "/./atlas.db-wal").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(db->Backup("").status().code(), absl::StatusCode::kInvalidArgument);

  const std::string nowhere = dir.File("no/such/dir/backup.db");
  const absl::StatusOr<AtlasDb::BackupReport> missing_dir = db->Backup(nowhere);
  EXPECT_FALSE(missing_dir.ok());
  EXPECT_THAT(missing_dir.status().message(), HasSubstr(nowhere));

  AtlasDb::BackupParams zero_step;
  zero_step.pages_per_step = 0;
  EXPECT_EQ(db->Backup(dir.File("b.db"), zero_step).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.File("b.db")));

  ASSERT_OK_AND_ASSIGN(const SubmapRecord still, db->GetSubmap(SubmapId(0)));
  EXPECT_EQ(still.version, 1u);
  RawDb raw(path);
  EXPECT_EQ(raw.QueryText("PRAGMA integrity_check"), "ok");
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Files in `dir` whose names start with `prefix`.
std::vector<std::string> FilesStartingWith(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) == 0) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(storage_BackupTest, AStopAlreadyRaisedCopiesNothingAndKeepsTheOldCopy) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  for (int i = 0; i < 5; ++i) WriteSubmap(*db, i);
  ASSERT_STATUS_OK(db->Backup(backup_path).status());
  WriteSubmap(*db, 5);

  int asked = 0;
  const absl::StatusOr<AtlasDb::BackupReport> stopped =
      db->Backup(backup_path, AtlasDb::BackupParams{}, [&] {
        ++asked;
        return absl::CancelledError("the client cancelled the call");
      });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
  EXPECT_THAT(stopped.status().message(), HasSubstr("backup: cancelled after copying 0 of"));
  EXPECT_THAT(stopped.status().message(), HasSubstr("the client cancelled the call"));
  EXPECT_EQ(asked, 1);
  EXPECT_EQ(FilesStartingWith(dir.path(), "backup.db"), std::vector<std::string>{"backup.db"});
  EXPECT_EQ(CheckCopyIsAPrefix(backup_path, 5).submaps, 5u);  // the old copy, untouched
}

TEST(storage_BackupTest, AStopRaisedAfterTheFirstStepEndsTheCopyAndRemovesIt) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  for (int i = 0; i < 40; ++i) WriteSubmap(*db, i);  // about 170 pages of 4 KiB

  AtlasDb::BackupParams params;
  params.pages_per_step = 8;
  int asked = 0;
  bool copy_existed = false;
  const absl::StatusOr<AtlasDb::BackupReport> stopped =
      db->Backup(backup_path, params, [&]() -> absl::Status {
        copy_existed |= std::filesystem::exists(backup_path + ".tmp");
        if (++asked == 1) return absl::OkStatus();
        return absl::DeadlineExceededError("the call's deadline passed");
      });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(stopped.status().message(), HasSubstr("backup: cancelled after copying 8 of"));
  EXPECT_EQ(asked, 2);
  EXPECT_TRUE(copy_existed);
  EXPECT_TRUE(FilesStartingWith(dir.path(), "backup.db").empty());

  // The database goes on as before, and the next backup is whole.
  WriteSubmap(*db, 40);
  ASSERT_STATUS_OK(db->Backup(backup_path, params).status());
  EXPECT_EQ(CheckCopyIsAPrefix(backup_path, 41).submaps, 41u);
}

// A write between every two steps restarts the copy each time; past max_restarts it reads one
// snapshot, finishes, and still asks `stop` before each step.
TEST(storage_BackupTest, WritesBetweenEveryStepEndInOneSnapshotThatCanStillBeStopped) {
  ScopedTempDir dir;
  const std::string path = dir.File("atlas.db");
  const std::string backup_path = dir.File("backup.db");
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, OpenFile(path));
  constexpr int kBefore = 30;
  for (int i = 0; i < kBefore; ++i) WriteSubmap(*db, i);
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> writer, OpenFile(path));

  AtlasDb::BackupParams params;
  params.pages_per_step = 8;
  params.max_restarts = 2;
  int next = kBefore;
  const auto write_each_step = [&]() -> absl::Status {
    if (next < kBefore + 60) WriteSubmap(*writer, next++);  // bounded
    return absl::OkStatus();
  };
  ASSERT_OK_AND_ASSIGN(const AtlasDb::BackupReport report,
                       db->Backup(backup_path, params, write_each_step));
  EXPECT_TRUE(report.finished_from_one_snapshot);
  EXPECT_EQ(report.restarts, params.max_restarts + 1);
  const size_t copied = CheckCopyIsAPrefix(backup_path, kBefore).submaps;
  EXPECT_LT(copied, static_cast<size_t>(next));  // the snapshot left later writes out
  // The writer was never blocked: every one of its writes went in.
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db->CountAll());
  EXPECT_EQ(counts.submaps, static_cast<uint64_t>(next));

  const std::string copy_bytes = FileBytes(backup_path);

  // The same, stopped once the snapshot is held: writes before steps 1 to 5 restart the copy
  // at steps 2, 3 and 4 (the snapshot follows step 4); it is stopped before step 7.
  int asked = 0;
  const absl::StatusOr<AtlasDb::BackupReport> stopped =
      db->Backup(backup_path, params, [&]() -> absl::Status {
        ++asked;
        if (asked <= 5) WriteSubmap(*writer, next++);
        return asked < 7 ? absl::OkStatus() : absl::UnavailableError("atlasd is shutting down");
      });
  EXPECT_EQ(asked, 7);
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(stopped.status().message(), HasSubstr("cancelled"));
  EXPECT_EQ(FilesStartingWith(dir.path(), "backup.db"), std::vector<std::string>{"backup.db"});
  EXPECT_TRUE(FileBytes(backup_path) == copy_bytes) << "the first copy changed";
}

TEST(storage_BackupTest, AnInMemoryDatabaseCanBeBackedUpToAFile) {
  ScopedTempDir dir;
  AtlasDb::Params params;
  params.path = ":memory:";
  ASSERT_OK_AND_ASSIGN(const std::unique_ptr<AtlasDb> db, AtlasDb::Open(params));
  for (int i = 0; i < 3; ++i) WriteSubmap(*db, i);
  ASSERT_STATUS_OK(db->Backup(dir.File("from_memory.db")).status());
  const CopyContents copied = CheckCopyIsAPrefix(dir.File("from_memory.db"), 3);
  EXPECT_EQ(copied.submaps, 3u);
  EXPECT_EQ(copied.edges, 2u);
}

}  // namespace
}  // namespace atlas::storage
