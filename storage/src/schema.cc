#include "schema.h"

#include <sqlite3.h>

#include <iterator>

#include "atlas/storage/atlas_db.h"
#include "migrations.h"
#include "sqlite_status.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"
#include "transaction.h"
#include "write_checks.h"

namespace atlas::storage::internal {
namespace {

static_assert(std::size(kMigrations) == AtlasDb::kSchemaVersion,
              "one migration per schema version");
static_assert(kMigrations[std::size(kMigrations) - 1].to_version == AtlasDb::kSchemaVersion,
              "the last migration must reach AtlasDb::kSchemaVersion");

absl::Status SetForeignKeys(sqlite3* db, bool on) {
  {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(
        Statement set,
        Statement::Prepare(db, on ? "PRAGMA foreign_keys = ON" : "PRAGMA foreign_keys = OFF",
                           "switch foreign keys for the migration"));
    ATLAS_STORAGE_RETURN_IF_ERROR(set.Run());
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement read, Statement::Prepare(db, "PRAGMA foreign_keys", "read foreign_keys"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, read.Step());
  if (!row || (read.ColumnInt64(0) != 0) != on) {
    return absl::InternalError(
        Cat("storage: migrate schema: could not switch foreign keys ", on ? "on" : "off"));
  }
  return absl::OkStatus();
}

// Runs one fixed multi-statement script with no parameters (sqlite3_exec prepares and runs
// each statement in turn) and checks that it reached its version.
absl::Status RunMigration(sqlite3* db, int from_version, const Migration& migration) {
  char* error = nullptr;
  const int rc = sqlite3_exec(db, migration.sql, nullptr, nullptr, &error);
  if (rc != SQLITE_OK) {
    absl::Status status = absl::Status(
        StatusCodeForSqlite(rc),
        Cat("storage: migrate schema from version ", from_version, " to ", migration.to_version,
            ": ", error != nullptr ? error : sqlite3_errstr(rc), " (sqlite ", rc, ")"));
    sqlite3_free(error);
    return status;
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int reached, ReadSchemaVersion(db));
  if (reached != migration.to_version) {
    return absl::InternalError(Cat("storage: migration to schema version ", migration.to_version,
                                   " left user_version at ", reached));
  }
  return absl::OkStatus();
}

// PRAGMA foreign_key_check answers one row per broken reference: table, rowid, parent table.
absl::Status CheckForeignKeys(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement check,
      Statement::Prepare(db, "PRAGMA foreign_key_check", "check foreign keys after migration"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool broken, check.Step());
  if (!broken) return absl::OkStatus();
  return absl::DataLossError(Cat("storage: migrate schema: row ", check.ColumnInt64(1), " of ",
                                 check.ColumnText(0), " references a missing row of ",
                                 check.ColumnText(2)));
}

absl::Status MigrateInTransaction(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(Transaction transaction, Transaction::Begin(db));
  // Read again under the write lock: another connection may have migrated since.
  ATLAS_STORAGE_ASSIGN_OR_RETURN(int version, ReadSchemaVersion(db));
  if (version > AtlasDb::kSchemaVersion) return NewerSchemaError(version);
  for (const Migration& migration : kMigrations) {
    if (migration.to_version <= version) continue;
    ATLAS_STORAGE_RETURN_IF_ERROR(RunMigration(db, version, migration));
    version = migration.to_version;
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckForeignKeys(db));
  return transaction.Commit();
}

}  // namespace

absl::StatusOr<int> ReadSchemaVersion(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement pragma, Statement::Prepare(db, "PRAGMA user_version", "read schema version"));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, pragma.Step());
  if (!row) return absl::InternalError("storage: read schema version: no answer");
  return static_cast<int>(pragma.ColumnInt64(0));
}

absl::Status MigrateSchema(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int version, ReadSchemaVersion(db));
  if (version > AtlasDb::kSchemaVersion) return NewerSchemaError(version);
  if (version == AtlasDb::kSchemaVersion) return absl::OkStatus();
  // Foreign keys are off while the scripts run: rebuilding a table (create, copy, drop,
  // rename) would otherwise fire the ON DELETE actions of the tables that reference it. The
  // pragma is a no-op inside a transaction, hence around it; MigrateInTransaction checks every
  // reference before it commits.
  ATLAS_STORAGE_RETURN_IF_ERROR(SetForeignKeys(db, false));
  const absl::Status migrated = MigrateInTransaction(db);
  const absl::Status restored = SetForeignKeys(db, true);
  return migrated.ok() ? restored : migrated;
}

}  // namespace atlas::storage::internal
