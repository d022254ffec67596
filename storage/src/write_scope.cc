#include "write_scope.h"

#include <sqlite3.h>

#include <utility>

#include "status_macros.h"

namespace atlas::storage::internal {

absl::StatusOr<WriteScope> WriteScope::Begin(sqlite3* db) {
  WriteScope scope;
  if (sqlite3_get_autocommit(db) != 0) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(Transaction transaction, Transaction::Begin(db));
    scope.transaction_.emplace(std::move(transaction));
  } else {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(Savepoint savepoint, Savepoint::Begin(db));
    scope.savepoint_.emplace(std::move(savepoint));
  }
  return scope;
}

absl::Status WriteScope::Commit() {
  if (transaction_) return transaction_->Commit();
  if (savepoint_) return savepoint_->Commit();
  return absl::FailedPreconditionError("storage: commit: write scope is not active");
}

}  // namespace atlas::storage::internal
