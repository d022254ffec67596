#include "savepoint.h"

#include <sqlite3.h>

#include <utility>

#include "statement.h"
#include "status_macros.h"

namespace atlas::storage::internal {
namespace {

// Every level uses the same name: RELEASE and ROLLBACK TO act on the innermost savepoint of
// that name, which is the one ending, because levels end in reverse order.
constexpr const char* kBegin = "SAVEPOINT atlas_unit";
constexpr const char* kRelease = "RELEASE atlas_unit";
constexpr const char* kRollback = "ROLLBACK TO atlas_unit";

}  // namespace

absl::StatusOr<Savepoint> Savepoint::Begin(sqlite3* db) {
  if (sqlite3_get_autocommit(db) != 0) {
    return absl::FailedPreconditionError(
        "storage: begin savepoint: no transaction is open (begin a Transaction first)");
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(Statement begin,
                                 Statement::Prepare(db, kBegin, "begin savepoint"));
  ATLAS_STORAGE_RETURN_IF_ERROR(begin.Run());
  return Savepoint(db);
}

Savepoint::Savepoint(Savepoint&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}

Savepoint::~Savepoint() {
  if (db_ == nullptr) return;
  // An error that made SQLite roll back the whole transaction took the savepoint with it.
  if (sqlite3_get_autocommit(db_) != 0) return;
  // ROLLBACK TO undoes the writes but keeps the savepoint on the stack; RELEASE pops it. A
  // failure cannot be reported from a destructor; the enclosing Transaction then rolls back
  // when its own error path ends it.
  sqlite3_exec(db_, kRollback, nullptr, nullptr, nullptr);
  sqlite3_exec(db_, kRelease, nullptr, nullptr, nullptr);
}

absl::Status Savepoint::Commit() {
  if (db_ == nullptr) {
    return absl::FailedPreconditionError("storage: release savepoint: savepoint is not active");
  }
  ATLAS_STORAGE_ASSIGN_OR_RETURN(Statement release,
                                 Statement::Prepare(db_, kRelease, "release savepoint"));
  ATLAS_STORAGE_RETURN_IF_ERROR(release.Run());
  db_ = nullptr;
  return absl::OkStatus();
}

}  // namespace atlas::storage::internal
