// Row operations on the anchor_pins table. No transaction of their own.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"

struct sqlite3;

namespace atlas::storage::internal {

// Pins the submap (again: a repeated pin moves it to the end of the pin order).
absl::Status UpsertAnchorPin(sqlite3* db, std::string_view submap_id, int64_t now_ms);
// In pin order, oldest first.
absl::StatusOr<std::vector<AtlasDb::AnchorPin>> SelectAnchorPins(sqlite3* db);
// Removes the submap's pin if it has one.
absl::Status DeleteAnchorPin(sqlite3* db, std::string_view submap_id);

}  // namespace atlas::storage::internal
