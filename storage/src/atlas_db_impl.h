// AtlasDb's private state, shared by the files that implement AtlasDb's calls.
//
// Thread safety: NOT thread-safe, like AtlasDb.
#pragma once

#include <memory>
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "connection.h"

namespace atlas::storage {

class AtlasDb::Impl {
 public:
  explicit Impl(std::unique_ptr<internal::Connection> connection)
      : connection_(std::move(connection)) {}
  sqlite3* db() const { return connection_->handle(); }
  const internal::Connection& connection() const { return *connection_; }

 private:
  std::unique_ptr<internal::Connection> connection_;
};

}  // namespace atlas::storage
