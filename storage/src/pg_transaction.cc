#include "pg_transaction.h"

#include <utility>

#include "status_macros.h"

namespace atlas::storage::internal {

absl::StatusOr<PgTransaction> PgTransaction::BeginWrite(PgConnection& connection) {
  if (connection.InTransaction()) {
    // One name for every level: PostgreSQL resolves a repeated savepoint name to the newest.
    ATLAS_STORAGE_RETURN_IF_ERROR(
        connection.ExecFixed("SAVEPOINT atlas_write", "begin a nested write"));
    return PgTransaction(connection, Level::kSavepoint);
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(connection.EnsureConnected());
  ATLAS_STORAGE_RETURN_IF_ERROR(connection.ExecFixed(
      "BEGIN ISOLATION LEVEL READ COMMITTED READ WRITE", "begin a write transaction"));
  PgTransaction transaction(connection, Level::kTop);
  PgArgs key;
  key.Int(kAtlasWriteLockKey);
  ATLAS_STORAGE_RETURN_IF_ERROR(
      connection
          .Exec("SELECT pg_advisory_xact_lock($1::bigint)", key, "wait for the atlas write lock")
          .status());
  return transaction;
}

absl::StatusOr<PgTransaction> PgTransaction::BeginRead(PgConnection& connection) {
  if (connection.InTransaction()) return PgTransaction(connection, Level::kEnclosed);
  ATLAS_STORAGE_RETURN_IF_ERROR(connection.EnsureConnected());
  ATLAS_STORAGE_RETURN_IF_ERROR(connection.ExecFixed(
      "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY", "begin a read snapshot"));
  return PgTransaction(connection, Level::kTop);
}

PgTransaction::PgTransaction(PgTransaction&& other) noexcept
    : connection_(other.connection_), level_(std::exchange(other.level_, Level::kDone)) {}

PgTransaction::~PgTransaction() {
  // Errors here leave nothing to do: a failed ROLLBACK means the connection is gone, and the
  // server rolls the transaction back itself.
  if (level_ == Level::kTop) {
    (void)connection_->ExecFixed("ROLLBACK", "roll back");
  } else if (level_ == Level::kSavepoint) {
    (void)connection_->ExecFixed("ROLLBACK TO SAVEPOINT atlas_write", "roll back a nested write");
    (void)connection_->ExecFixed("RELEASE SAVEPOINT atlas_write", "end a nested write");
  }
}

absl::Status PgTransaction::Commit() {
  const Level level = std::exchange(level_, Level::kDone);
  if (connection_->TransactionFailed() && level != Level::kDone) {
    level_ = level;  // the destructor rolls back
    return absl::InternalError("storage: commit: the transaction failed earlier");
  }
  switch (level) {
    case Level::kTop:
      return connection_->ExecFixed("COMMIT", "commit");
    case Level::kSavepoint:
      return connection_->ExecFixed("RELEASE SAVEPOINT atlas_write", "commit a nested write");
    case Level::kEnclosed:
      return absl::OkStatus();
    case Level::kDone:
      break;
  }
  return absl::FailedPreconditionError("storage: commit: transaction is not active");
}

}  // namespace atlas::storage::internal
