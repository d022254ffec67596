#include "backup.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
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

// Runs the page copy to completion; returns how many times other connections' writes
// restarted it.
absl::StatusOr<AtlasDb::BackupReport> CopyPages(sqlite3* source, sqlite3* dest,
                                                const std::string& dest_path,
                                                const AtlasDb::BackupParams& params) {
  sqlite3_backup* backup = sqlite3_backup_init(dest, "main", source, "main");
  if (backup == nullptr) {
    return SqliteError(dest, sqlite3_errcode(dest), Cat("backup: start copy to '", dest_path, "'"));
  }
  AtlasDb::BackupReport report;
  int pages_per_step = params.pages_per_step;
  int last_remaining = -1;
  int busy_retries = 0;
  int rc = SQLITE_OK;
  while (true) {
    rc = sqlite3_backup_step(backup, pages_per_step);
    if (rc == SQLITE_DONE) break;
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      if (++busy_retries > params.max_busy_retries) break;
      sqlite3_sleep(params.pause_ms);
      continue;
    }
    if (rc != SQLITE_OK) break;
    // Another connection's write makes the next step start over from the first page, so more
    // pages remain than after the step before.
    const int remaining = sqlite3_backup_remaining(backup);
    if (last_remaining >= 0 && remaining > last_remaining) ++report.restarts;
    last_remaining = remaining;
    if (report.restarts > params.max_restarts) {
      pages_per_step = -1;  // the rest from one read snapshot; WAL writers go on beside it
      report.finished_in_one_step = true;
    }
    sqlite3_sleep(params.pause_ms);
  }
  report.pages = static_cast<uint64_t>(sqlite3_backup_pagecount(backup));
  // finish releases the locks and reports the first error of the copy, if any.
  const int finish_rc = sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) {
    return SqliteError(
        dest, rc == SQLITE_OK ? finish_rc : rc,
        Cat("backup: copy pages to '", dest_path, "' (", busy_retries, " busy retries)"));
  }
  if (finish_rc != SQLITE_OK) {
    return SqliteError(dest, finish_rc, Cat("backup: finish copy to '", dest_path, "'"));
  }
  return report;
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
                                                     const AtlasDb::BackupParams& params) {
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
    ATLAS_STORAGE_ASSIGN_OR_RETURN(report, CopyPages(source, dest->handle(), tmp_path, params));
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
