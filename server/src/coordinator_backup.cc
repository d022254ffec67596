// The coordinator's online backup: a copy of the database made through a connection of its own,
// so that the shared connection (and its lock) stays free for uploads, jobs and reads.
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "atlas/server/backup_files.h"
#include "atlas/server/coordinator.h"

namespace atlas::server {
namespace {

bool HasDatabaseFile(const std::string& db_path) {
  return !db_path.empty() && db_path != ":memory:" && !storage::AtlasDb::IsPostgresUrl(db_path);
}

absl::Status Cancelled(const absl::Status& why, const char* when) {
  return absl::Status(why.code(), absl::StrCat("backup cancelled ", when, ": ", why.message()));
}

}  // namespace

void Coordinator::RemoveStaleBackupCopies() {
  if (!HasDatabaseFile(params_.db_path)) return;
  auto removed = server::RemoveStaleBackupCopies(params_.db_path);
  if (!removed.ok()) {
    // Serving goes on: a stale copy only takes disk space.
    logger_->warn("event=stale_backup_copies_kept error=\"{}\"",
                  std::string(removed.status().message()));
    return;
  }
  for (const std::string& path : *removed) {
    logger_->info("event=stale_backup_copy_removed path={}", path);
  }
}

absl::StatusOr<Coordinator::BackupCopy> Coordinator::Backup(const alignment::StopCheck& stop) {
  const auto check_stop = [&]() -> absl::Status {
    if (backups_stopped()) return absl::UnavailableError("atlasd is shutting down");
    return stop ? stop() : absl::OkStatus();
  };
  if (storage::AtlasDb::IsPostgresUrl(params_.db_path)) {
    return absl::FailedPreconditionError(
        "backup of a PostgreSQL atlas is made with PostgreSQL's own tools (pg_dump, "
        "pg_basebackup), not by atlasd");
  }
  if (!HasDatabaseFile(params_.db_path)) {
    return absl::FailedPreconditionError(
        "backup needs a database file; this atlas is held in memory");
  }
  if (auto status = check_stop(); !status.ok()) return Cancelled(status, "before it began");
  // The copy's own connection reads in WAL snapshots beside the shared connection's writes; a
  // write between two page steps restarts the copy, and after a few restarts storage copies
  // the rest from one snapshot, which blocks no writer.
  auto source = storage::AtlasDb::Open(storage::AtlasDb::Params{params_.db_path});
  if (!source.ok()) {
    return absl::Status(source.status().code(),
                        absl::StrCat("backup: cannot open the database '", params_.db_path,
                                     "' for the copy: ", source.status().message()));
  }
  BackupCopy copy;
  copy.file =
      std::make_unique<TempFile>(BackupCopyPath(params_.db_path, backups_made_.fetch_add(1) + 1));
  // Asked between the copy's steps: a cancelled call, its deadline or a shutdown end it there.
  auto report = (*source)->Backup(copy.file->path(), storage::AtlasDb::BackupParams{}, check_stop);
  if (!report.ok()) return report.status();
  if (auto status = check_stop(); !status.ok()) return Cancelled(status, "after the copy");
  copy.report = *report;
  copy.schema_version = (*source)->SchemaVersion();
  logger_->info("event=backup_made path={} bytes={} pages={} restarts={}", copy.file->path(),
                copy.report.bytes, copy.report.pages, copy.report.restarts);
  return copy;
}

}  // namespace atlas::server
