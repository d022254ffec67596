#include "pg_schema.h"

#include <iterator>

#include "atlas/storage/atlas_db.h"
#include "pg_migrations.h"
#include "pg_transaction.h"
#include "status_macros.h"
#include "str_cat.h"
#include "write_checks.h"

namespace atlas::storage::internal {
namespace {

static_assert(kPgMigrations[std::size(kPgMigrations) - 1].to_version == AtlasDb::kSchemaVersion,
              "the last PostgreSQL migration must reach AtlasDb::kSchemaVersion");

absl::Status RunPgMigration(PgConnection& connection, int from_version,
                            const PgMigration& migration) {
  ATLAS_STORAGE_RETURN_IF_ERROR(connection.ExecFixed(
      migration.sql,
      Cat("migrate schema from version ", from_version, " to ", migration.to_version)));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int reached, ReadPgSchemaVersion(connection));
  if (reached != migration.to_version) {
    return absl::InternalError(Cat("storage: migration to schema version ", migration.to_version,
                                   " left the schema at version ", reached));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<int> ReadPgSchemaVersion(PgConnection& connection) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult table, connection.Exec("SELECT to_regclass('atlas_schema') IS NOT NULL", PgArgs(),
                                      "find the schema version table"));
  if (table.rows() != 1 || table.Row(0).ColumnText(0) != "t") return 0;
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult version,
      connection.Exec("SELECT version FROM atlas_schema", PgArgs(), "read schema version"));
  if (version.rows() != 1) {
    return absl::DataLossError(
        Cat("storage: read schema version: atlas_schema holds ", version.rows(), " rows, not 1"));
  }
  return static_cast<int>(version.Row(0).ColumnInt64(0));
}

absl::Status MigratePgSchema(PgConnection& connection) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int seen, ReadPgSchemaVersion(connection));
  if (seen > AtlasDb::kSchemaVersion) return NewerSchemaError(seen);
  if (seen == AtlasDb::kSchemaVersion) return absl::OkStatus();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgTransaction transaction, PgTransaction::BeginWrite(connection));
  // Read again under the write lock: another node may have migrated since.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(int version, ReadPgSchemaVersion(connection));
  if (version > AtlasDb::kSchemaVersion) return NewerSchemaError(version);
  for (const PgMigration& migration : kPgMigrations) {
    if (migration.to_version <= version) continue;
    ATLAS_STORAGE_RETURN_IF_ERROR(RunPgMigration(connection, version, migration));
    version = migration.to_version;
  }
  return transaction.Commit();
}

}  // namespace atlas::storage::internal
