// A nestable unit of writes inside an open transaction (RAII): SAVEPOINT at Begin(), RELEASE at
// Commit(), and in the destructor, unless committed, ROLLBACK TO and RELEASE, which undo the
// writes made since Begin() and leave the enclosing transaction open and unharmed.
//
// Savepoints nest: each level is its own Savepoint, and they must end in reverse order of their
// Begin() (as scopes do). The outermost level is a Transaction (BEGIN IMMEDIATE), because a
// SAVEPOINT outside a transaction would start a deferred one; WriteScope picks between the two.
//
// Thread safety: NOT thread-safe, like the connection it runs on.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

struct sqlite3;

namespace atlas::storage::internal {

class Savepoint {
 public:
  // FAILED_PRECONDITION when no transaction is open on `db`.
  static absl::StatusOr<Savepoint> Begin(sqlite3* db);

  Savepoint(Savepoint&& other) noexcept;
  Savepoint& operator=(Savepoint&&) = delete;
  Savepoint(const Savepoint&) = delete;
  Savepoint& operator=(const Savepoint&) = delete;
  ~Savepoint();

  // Keeps the writes as part of the enclosing transaction (they become durable when it
  // commits). On failure the savepoint stays open and is rolled back by the destructor.
  absl::Status Commit();

 private:
  explicit Savepoint(sqlite3* db) : db_(db) {}

  sqlite3* db_ = nullptr;  // null once committed or moved from
};

}  // namespace atlas::storage::internal
