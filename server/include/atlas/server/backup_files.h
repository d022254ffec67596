// The temporary database copies atlasd makes beside its database for the Backup RPC: their
// names, and the removal of those a killed atlasd left. A copy is in use only by the atlasd that
// holds the database lock, and only while one call streams it, so any copy found at start-up is
// stale. The names are atlasd's own ("<db>.backup-in-progress-N"), so a backup someone made
// beside the database under another name is never taken for one.
//
// Thread safety: stateless functions over the file system; safe to call concurrently.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace atlas::server {

// "<db_path>.backup-in-progress-<number>".
std::string BackupCopyPath(const std::string& db_path, uint64_t number);

// True when `file_name` (a name in the database's directory) is a copy of `db_path` named by
// BackupCopyPath, or one of the files storage writes beside a copy while it is unfinished
// (".tmp", ".tmp-journal", ".tmp-wal", ".tmp-shm").
bool IsBackupCopyName(const std::string& db_path, const std::string& file_name);

// Removes every file beside `db_path` that IsBackupCopyName accepts; returns their paths. An
// error names the file (or the directory) it failed on; the files removed before it stay removed.
absl::StatusOr<std::vector<std::string>> RemoveStaleBackupCopies(const std::string& db_path);

}  // namespace atlas::server
