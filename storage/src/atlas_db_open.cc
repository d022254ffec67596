// AtlasDb::Open: picks the backend from the path.
#include <string_view>

#include "atlas/storage/atlas_db.h"
#include "pg_atlas_db.h"
#include "pg_connection.h"
#include "sqlite_atlas_db.h"

namespace atlas::storage {

bool AtlasDb::IsPostgresUrl(std::string_view path) {
  return path.rfind("postgresql://", 0) == 0 || path.rfind("postgres://", 0) == 0;
}

absl::Status AtlasDb::CheckPath(std::string_view path) {
  if (IsPostgresUrl(path)) return internal::CheckPostgresUrl(path);
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<AtlasDb>> AtlasDb::Open(const Params& params) {
  if (IsPostgresUrl(params.path)) return internal::PgAtlasDb::Open(params);
  return internal::SqliteAtlasDb::Open(params);
}

}  // namespace atlas::storage
