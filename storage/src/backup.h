// An online copy of an open database with SQLite's backup API, written next to its destination
// and renamed into place only when complete and checked.
//
// Thread safety: stateless function; the source connection itself is single-threaded.
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"

struct sqlite3;

namespace atlas::storage::internal {

// Copies `source` (its "main" database) to `dest_path`. Steps of params.pages_per_step pages,
// with a pause between them, let other connections write meanwhile; when their writes restart
// the copy more than params.max_restarts times, the remaining steps read one snapshot. `stop`
// (when given) is asked before each step and ends the copy when it answers an error. The copy
// goes to `dest_path`.tmp, is synced and checked (PRAGMA quick_check), then renamed over
// `dest_path` (its stale -wal and -shm files removed first), so `dest_path` is either the old
// file or the complete copy.
absl::StatusOr<AtlasDb::BackupReport> BackupDatabase(sqlite3* source, const std::string& dest_path,
                                                     const AtlasDb::BackupParams& params,
                                                     const AtlasDb::BackupStop& stop);

}  // namespace atlas::storage::internal
