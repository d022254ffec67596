// SqliteAtlasDb: the optimised pose sets.
#include "atlas/storage/atlas_db.h"
#include "clock.h"
#include "pose_table.h"
#include "sqlite_atlas_db.h"
#include "status_macros.h"
#include "write_checks.h"
#include "write_scope.h"

namespace atlas::storage {

absl::StatusOr<int64_t> internal::SqliteAtlasDb::StorePoseSet(const PoseSet& set) {
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::ValidatePoseSet(set));
  sqlite3* db = handle();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(internal::WriteScope scope, internal::WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int64_t version,
                                 internal::InsertPoseSet(db, set, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeletePoseSetsBefore(db, version));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return version;
}

absl::StatusOr<PoseSet> internal::SqliteAtlasDb::NewestPoseSet() {
  return internal::SelectNewestPoseSet(handle());
}

}  // namespace atlas::storage
