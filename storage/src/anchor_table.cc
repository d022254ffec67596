#include "anchor_table.h"

#include <utility>

#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {

absl::Status UpsertAnchorPin(sqlite3* db, std::string_view submap_id, int64_t now_ms) {
  // Delete and insert rather than update, so the pin takes a new pin_id: "latest pin" is the
  // order of the pins even when the wall clock stepped back.
  ATLAS_STORAGE_RETURN_IF_ERROR(DeleteAnchorPin(db, submap_id));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement insert,
      Statement::Prepare(db, "INSERT INTO anchor_pins (submap_id, pinned_ms) VALUES (?1, ?2)",
                         Cat("pin anchor '", submap_id, "'")));
  insert.BindText(1, submap_id).BindInt64(2, now_ms);
  return insert.Run();
}

absl::StatusOr<std::vector<AtlasDb::AnchorPin>> SelectAnchorPins(sqlite3* db) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement query,
      Statement::Prepare(db, "SELECT submap_id, pinned_ms FROM anchor_pins ORDER BY pin_id",
                         "list anchor pins"));
  std::vector<AtlasDb::AnchorPin> pins;
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    AtlasDb::AnchorPin pin;
    pin.submap_id = query.ColumnText(0);
    pin.pinned_unix_ms = query.ColumnInt64(1);
    pins.push_back(std::move(pin));
  }
  return pins;
}

absl::Status DeleteAnchorPin(sqlite3* db, std::string_view submap_id) {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      Statement erase, Statement::Prepare(db, "DELETE FROM anchor_pins WHERE submap_id = ?1",
                                          Cat("unpin anchor '", submap_id, "'")));
  erase.BindText(1, submap_id);
  return erase.Run();
}

}  // namespace atlas::storage::internal
