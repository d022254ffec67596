// AtlasDb: the optimised pose sets.
#include <cmath>

#include "atlas/storage/atlas_db.h"
#include "atlas_db_impl.h"
#include "clock.h"
#include "pose_table.h"
#include "status_macros.h"
#include "str_cat.h"
#include "write_scope.h"

namespace atlas::storage {
namespace {

using internal::Cat;

absl::Status ValidatePoseSet(const PoseSet& set) {
  for (const OptimisedPose& pose : set.poses) {
    const auto invalid = [&](std::string_view why) {
      return absl::InvalidArgumentError(
          Cat("storage: store pose set: submap '", pose.submap_id, "' ", why));
    };
    if (pose.submap_id.empty()) return invalid("has an empty id");
    if (pose.component_id.empty()) return invalid("has an empty component id");
    if (pose.submap_version == 0) return invalid("has version 0");
    if (!pose.T_component_submap.allFinite()) return invalid("has a non-finite pose");
  }
  for (const SuspectEdge& suspect : set.suspects) {
    if (!std::isfinite(suspect.rotation_deg) || !std::isfinite(suspect.translation_m)) {
      return absl::InvalidArgumentError(Cat("storage: store pose set: suspect edge ",
                                            suspect.edge_id, " has a non-finite residual"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<int64_t> AtlasDb::StorePoseSet(const PoseSet& set) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidatePoseSet(set));
  sqlite3* db = impl_->db();
  ATLAS_STORAGE_ASSIGN_OR_RETURN(internal::WriteScope scope, internal::WriteScope::Begin(db));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const int64_t version,
                                 internal::InsertPoseSet(db, set, internal::NowUnixMs()));
  ATLAS_STORAGE_RETURN_IF_ERROR(internal::DeletePoseSetsBefore(db, version));
  ATLAS_STORAGE_RETURN_IF_ERROR(scope.Commit());
  return version;
}

absl::StatusOr<PoseSet> AtlasDb::NewestPoseSet() {
  return internal::SelectNewestPoseSet(impl_->db());
}

}  // namespace atlas::storage
