// The units PostgreSQL atlas calls run in (RAII, rolled back unless committed):
//   Write  READ COMMITTED holding the atlas's transaction-scoped advisory lock, so the writers
//          of every connection (every atlasd node) run one at a time, as SQLite's BEGIN
//          IMMEDIATE makes them: each write reads what the previous one committed, and version
//          numbers, edge checks and job commits need no retry loop. Inside an open transaction
//          (a call made from inside another, e.g. DeleteSubmap's relink) it is a savepoint, so
//          its error undoes only its own writes.
//   Read   REPEATABLE READ READ ONLY: the several statements of one read see one snapshot.
//          Inside an open transaction it reads in that transaction.
//
// Thread safety: NOT thread-safe, like the connection it runs on.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "pg_connection.h"

namespace atlas::storage::internal {

// The key of the advisory lock every atlas writer takes ("atlas" in ASCII).
inline constexpr int64_t kAtlasWriteLockKey = 0x61746c6173;

class PgTransaction {
 public:
  static absl::StatusOr<PgTransaction> BeginWrite(PgConnection& connection);
  static absl::StatusOr<PgTransaction> BeginRead(PgConnection& connection);

  PgTransaction(PgTransaction&& other) noexcept;
  PgTransaction& operator=(PgTransaction&&) = delete;
  PgTransaction(const PgTransaction&) = delete;
  ~PgTransaction();

  // Commits the transaction, or releases the savepoint into the enclosing one.
  absl::Status Commit();

 private:
  enum class Level { kDone, kTop, kSavepoint, kEnclosed };
  PgTransaction(PgConnection& connection, Level level) : connection_(&connection), level_(level) {}

  PgConnection* connection_;
  Level level_;
};

}  // namespace atlas::storage::internal
