// The coordinator's online backup: a copy of the database made through a connection of its own,
// so that the shared connection (and its lock) stays free for uploads, jobs and reads.
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "atlas/server/coordinator.h"

namespace atlas::server {

absl::StatusOr<Coordinator::BackupCopy> Coordinator::Backup(const alignment::StopCheck& stop) {
  const auto check_stop = [&]() -> absl::Status {
    if (stopping_) return absl::UnavailableError("atlasd is shutting down");
    return stop ? stop() : absl::OkStatus();
  };
  if (params_.db_path.empty() || params_.db_path == ":memory:") {
    return absl::FailedPreconditionError(
        "backup needs a database file; this atlas is held in memory");
  }
  if (auto status = check_stop(); !status.ok()) return status;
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
  copy.file = std::make_unique<TempFile>(
      absl::StrCat(params_.db_path, ".backup-", backups_made_.fetch_add(1) + 1));
  auto report = (*source)->Backup(copy.file->path());
  if (!report.ok()) return report.status();
  if (auto status = check_stop(); !status.ok()) return status;
  copy.report = *report;
  copy.schema_version = (*source)->SchemaVersion();
  logger_->info("event=backup_made path={} bytes={} pages={} restarts={}", copy.file->path(),
                copy.report.bytes, copy.report.pages, copy.report.restarts);
  return copy;
}

}  // namespace atlas::server
