#include "backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <system_error>
#include <utility>

#include "connection.h"
#include "sqlite_status.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

namespace fs = std::filesystem;

absl::Status FileError(std::string_view what, const std::string& path,
                       const std::error_code& error) {
  return absl::Status(absl::ErrnoToStatusCode(error.value()),
                      Cat("storage: backup: ", what, " '", path, "': ", error.message()));
}

absl::Status RemoveIfPresent(const std::string& path) {
  std::error_code error;
  fs::remove(path, error);  // false without error when there is nothing to remove
  return error ? FileError("remove", path, error) : absl::OkStatus();
}

// The database file and the files SQLite keeps beside it.
std::vector<std::string> WithSideFiles(const std::string& path) {
  return {path, path + "-journal", path + "-wal", path + "-shm"};
}

// Removes the files of an unfinished copy when the backup fails before its rename.
class TempFiles {
 public:
  explicit TempFiles(std::string path) : path_(std::move(path)) {}
  ~TempFiles() {
    if (path_.empty()) return;
    for (const std::string& file : WithSideFiles(path_)) {
      std::error_code ignored;  // best effort on a path that already failed
      fs::remove(file, ignored);
    }
  }
  TempFiles(const TempFiles&) = delete;
  TempFiles& operator=(const TempFiles&) = delete;
  void Release() { path_.clear(); }

 private:
  std::string path_;
};

// Refuses a destination that is the live database or one of its side files: the rename would
// replace the file under every open connection.
absl::Status CheckNotTheSource(sqlite3* source, const std::string& dest_path) {
  const char* source_file = sqlite3_db_filename(source, "main");
  if (source_file == nullptr || source_file[0] == '\0') return absl::OkStatus();  // in memory
  std::error_code error;
  const fs::path dest = fs::weakly_canonical(dest_path, error);
  if (error) return FileError("resolve", dest_path, error);
  for (const std::string& file : WithSideFiles(source_file)) {
    const fs::path live = fs::weakly_canonical(file, error);
    if (!error && live == dest) {
      return absl::InvalidArgumentError(Cat("storage: backup: destination '", dest_path,
                                            "' is the live database file '", file, "'"));
    }
  }
  return absl::OkStatus();
}

// Answers the first column of a one-row PRAGMA as text.
absl::StatusOr<std::string> PragmaText(sqlite3* db, const char* sql, const std::string& what) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(Statement pragma, Statement::Prepare(db, sql, what));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, pragma.Step());
  return row ? pragma.ColumnText(0) : std::string();
}

// A read transaction held on the source: every later copy step reads this one snapshot, so
// other connections' writes no longer restart the copy, and in WAL mode none of them waits for
// it. Ended (ROLLBACK: nothing was written) when destroyed.
class ReadSnapshot {
 public:
  // Null when the connection is inside a transaction already (that one holds the snapshot).
  static absl::StatusOr<std::unique_ptr<ReadSnapshot>> Begin(sqlite3* db) {
    if (sqlite3_get_autocommit(db) == 0) return nullptr;
    ATLAS_STORAGE_ASSIGN_OR_RETURN(Statement begin,
                                   Statement::Prepare(db, "BEGIN", "backup: begin read snapshot"));
    ATLAS_STORAGE_RETURN_IF_ERROR(begin.Run());
    std::unique_ptr<ReadSnapshot> snapshot(new ReadSnapshot(db));
    // BEGIN is deferred: the first read is what takes the snapshot.
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        Statement read,
        Statement::Prepare(db, "SELECT count(*) FROM sqlite_master", "backup: take read snapshot"));
    ATLAS_STORAGE_RETURN_IF_ERROR(read.Step().status());
    return snapshot;
  }
  ~ReadSnapshot() {
    absl::StatusOr<Statement> rollback =
        Statement::Prepare(db_, "ROLLBACK", "backup: end read snapshot");
    if (rollback.ok()) rollback->Run().IgnoreError();  // a failed read-only end loses nothing
  }
  ReadSnapshot(const ReadSnapshot&) = delete;
  ReadSnapshot& operator=(const ReadSnapshot&) = delete;

 private:
  explicit ReadSnapshot(sqlite3* db) : db_(db) {}
  sqlite3* db_;
};

// One run of the page copy: the steps, their retries, restarts and the reason it ended early.
class PageCopy {
 public:
  PageCopy(sqlite3* source, sqlite3_backup* backup, const AtlasDb::BackupParams& params)
      : source_(source), backup_(backup), params_(params) {}

  // Copies until SQLite's step says done or fails (`rc()` says which), or until `stop` answers
  // an error (`cancelled()`), which is returned, as is a failure to take the snapshot.
  absl::Status Run(const AtlasDb::BackupStop& stop) {
    while (true) {
      if (absl::Status stopped = stop ? stop() : absl::OkStatus(); !stopped.ok()) {
        cancelled_ = true;
        return stopped;
      }
      rc_ = sqlite3_backup_step(backup_, params_.pages_per_step);
      if (rc_ == SQLITE_DONE) return absl::OkStatus();
      if (rc_ == SQLITE_BUSY || rc_ == SQLITE_LOCKED) {
        if (++busy_retries_ > params_.max_busy_retries) return absl::OkStatus();
        sqlite3_sleep(params_.pause_ms);
        continue;
      }
      if (rc_ != SQLITE_OK) return absl::OkStatus();
      ATLAS_STORAGE_RETURN_IF_ERROR(NoteRestarts());
      sqlite3_sleep(params_.pause_ms);
    }
  }
  int rc() const { return rc_; }
  bool cancelled() const { return cancelled_; }
  int busy_retries() const { return busy_retries_; }
  AtlasDb::BackupReport& report() { return report_; }
  // Ends the snapshot (if one was taken) once the copy is finished.
  void EndSnapshot() { snapshot_.reset(); }

 private:
  // Another connection's write makes the next step start over from the first page, so more
  // pages remain than after the step before.
  absl::Status NoteRestarts() {
    const int remaining = sqlite3_backup_remaining(backup_);
    if (last_remaining_ >= 0 && remaining > last_remaining_) ++report_.restarts;
    last_remaining_ = remaining;
    if (report_.restarts <= params_.max_restarts || report_.finished_from_one_snapshot) {
      return absl::OkStatus();
    }
    ATLAS_STORAGE_ASSIGN_OR_RETURN(snapshot_, ReadSnapshot::Begin(source_));
    report_.finished_from_one_snapshot = true;
    return absl::OkStatus();
  }

  sqlite3* source_;
  sqlite3_backup* backup_;
  const AtlasDb::BackupParams& params_;
  std::unique_ptr<ReadSnapshot> snapshot_;
  AtlasDb::BackupReport report_;
  int last_remaining_ = -1;
  int busy_retries_ = 0;
  int rc_ = SQLITE_OK;
  bool cancelled_ = false;
};

// Runs the page copy to completion, or until `stop` answers an error.
absl::StatusOr<AtlasDb::BackupReport> CopyPages(sqlite3* source, sqlite3* dest,
                                                const std::string& dest_path,
                                                const AtlasDb::BackupParams& params,
                                                const AtlasDb::BackupStop& stop) {
  sqlite3_backup* backup = sqlite3_backup_init(dest, "main", source, "main");
  if (backup == nullptr) {
    return SqliteError(dest, sqlite3_errcode(dest), Cat("backup: start copy to '", dest_path, "'"));
  }
  PageCopy copy(source, backup, params);
  const absl::Status ended = copy.Run(stop);
  const int total = sqlite3_backup_pagecount(backup);
  const int copied = total - sqlite3_backup_remaining(backup);
  copy.report().pages = static_cast<uint64_t>(total);
  // finish releases the locks and reports the first error of the copy, if any.
  const int finish_rc = sqlite3_backup_finish(backup);
  copy.EndSnapshot();
  if (!ended.ok() && !copy.cancelled()) return ended;
  if (!ended.ok()) {
    return absl::Status(ended.code(),
                        Cat("storage: backup: cancelled after copying ", copied, " of ", total,
                            " pages to '", dest_path, "': ", ended.message()));
  }
  if (copy.rc() != SQLITE_DONE) {
    return SqliteError(
        dest, copy.rc() == SQLITE_OK ? finish_rc : copy.rc(),
        Cat("backup: copy pages to '", dest_path, "' (", copy.busy_retries(), " busy retries)"));
  }
  if (finish_rc != SQLITE_OK) {
    return SqliteError(dest, finish_rc, Cat("backup: finish copy to '", dest_path, "'"));
  }
  return copy.report();
}

// The copy is checked and made a single self-contained file (rollback journal mode; AtlasDb
// switches it back to WAL when it opens it).
absl::Status CheckAndDetachCopy(sqlite3* dest, const std::string& tmp_path) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      const std::string check,
      PragmaText(dest, "PRAGMA quick_check", Cat("backup: check copy '", tmp_path, "'")));
  if (check != "ok") {
    return absl::DataLossError(
        Cat("storage: backup: the copy '", tmp_path, "' failed its check: ", check));
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const std::string mode,
                                 PragmaText(dest, "PRAGMA journal_mode = DELETE",
                                            Cat("backup: set journal mode of '", tmp_path, "'")));
  if (mode != "delete") {
    return absl::InternalError(
        Cat("storage: backup: the copy '", tmp_path, "' stayed in journal mode '", mode, "'"));
  }
  return absl::OkStatus();
}

// Makes a rename in `dir` durable.
absl::Status SyncDirectory(const fs::path& dir) {
  const std::string path = dir.empty() ? std::string(".") : dir.string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0)
    return FileError("open directory", path, std::error_code(errno, std::generic_category()));
  const int rc = ::fsync(fd);
  const int sync_errno = errno;
  ::close(fd);
  if (rc != 0)
    return FileError("sync directory", path, std::error_code(sync_errno, std::generic_category()));
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<AtlasDb::BackupReport> BackupDatabase(sqlite3* source, const std::string& dest_path,
                                                     const AtlasDb::BackupParams& params,
                                                     const AtlasDb::BackupStop& stop) {
  if (dest_path.empty())
    return absl::InvalidArgumentError("storage: backup: empty destination path");
  if (params.pages_per_step <= 0 && params.pages_per_step != -1) {
    return absl::InvalidArgumentError(Cat("storage: backup: pages_per_step ", params.pages_per_step,
                                          " is neither positive nor -1"));
  }
  if (params.pause_ms < 0 || params.max_restarts < 0 || params.max_busy_retries < 0) {
    return absl::InvalidArgumentError(
        "storage: backup: negative pause_ms, max_restarts or max_busy_retries");
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNotTheSource(source, dest_path));
  const std::string tmp_path = dest_path + ".tmp";
  for (const std::string& stale : WithSideFiles(tmp_path)) {
    ATLAS_STORAGE_RETURN_IF_ERROR(RemoveIfPresent(stale));  // left by a backup that died
  }
  TempFiles cleanup(tmp_path);
  AtlasDb::BackupReport report;
  {
    Connection::Params dest_params;
    dest_params.path = tmp_path;
    ATLAS_STORAGE_ASSIGN_OR_RETURN(std::unique_ptr<Connection> dest, Connection::Open(dest_params));
    ATLAS_STORAGE_ASSIGN_OR_RETURN(report,
                                   CopyPages(source, dest->handle(), tmp_path, params, stop));
    ATLAS_STORAGE_RETURN_IF_ERROR(CheckAndDetachCopy(dest->handle(), tmp_path));
  }  // closed: the copy is complete on disk (synchronous=FULL in rollback journal mode)
  // A -wal left beside an older file at dest_path would be replayed into the copy.
  ATLAS_STORAGE_RETURN_IF_ERROR(RemoveIfPresent(dest_path + "-wal"));
  ATLAS_STORAGE_RETURN_IF_ERROR(RemoveIfPresent(dest_path + "-shm"));
  std::error_code error;
  fs::rename(tmp_path, dest_path, error);
  if (error) return FileError(Cat("rename '", tmp_path, "' to"), dest_path, error);
  cleanup.Release();
  ATLAS_STORAGE_RETURN_IF_ERROR(SyncDirectory(fs::path(dest_path).parent_path()));
  report.bytes = fs::file_size(dest_path, error);
  if (error) return FileError("size of", dest_path, error);
  return report;
}

}  // namespace atlas::storage::internal
