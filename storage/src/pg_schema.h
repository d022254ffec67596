// The schema of a PostgreSQL atlas and its migrations, tracked in the one-row atlas_schema
// table (0 when the database holds no atlas yet).
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "pg_connection.h"

namespace atlas::storage::internal {

// The atlas schema version of the database (0 for a database without the atlas tables).
absl::StatusOr<int> ReadPgSchemaVersion(PgConnection& connection);

// Brings the database to AtlasDb::kSchemaVersion in one write transaction holding the atlas
// write lock, so a node migrating at the same time waits, then finds nothing left to do. A
// database newer than this build is refused with FAILED_PRECONDITION and left untouched.
absl::Status MigratePgSchema(PgConnection& connection);

}  // namespace atlas::storage::internal
