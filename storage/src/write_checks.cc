#include "write_checks.h"

#include <cmath>

#include "status_macros.h"
#include "str_cat.h"
#include "validation.h"

namespace atlas::storage::internal {

std::string InsertName(const EdgeRecord& edge) {
  return Cat("insert edge '", edge.from_submap_id, "' -> '", edge.to_submap_id, "'");
}

std::string StatusChangeName(int64_t edge_id) {
  return Cat("commit edges: set status of edge ", edge_id);
}

absl::Status ValidateNewEdge(const EdgeRecord& edge) {
  ATLAS_STORAGE_RETURN_IF_ERROR(ValidateEdge(edge));
  return ValidateSupersededBy(InsertName(edge), 0, edge.status, edge.superseded_by);
}

absl::Status ValidateStatusChange(std::string_view what, EdgeStatus status, int64_t edge_id,
                                  int64_t superseded_by) {
  if (!IsKnownEdgeStatus(status)) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": unknown status ", static_cast<int>(status)));
  }
  return ValidateSupersededBy(what, edge_id, status, superseded_by);
}

namespace {

absl::Status ValidateCommitChange(const AtlasDb::EdgeCommit::StatusChange& change,
                                  size_t insert_count) {
  const std::string what = StatusChangeName(change.edge_id);
  if (!IsKnownEdgeStatus(change.status)) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": unknown status ", static_cast<int>(change.status)));
  }
  const int index = change.superseded_by_insert;
  if (index < -1 || (index >= 0 && static_cast<size_t>(index) >= insert_count)) {
    return absl::InvalidArgumentError(Cat("storage: ", what, ": superseded_by_insert ", index,
                                          " is not an index into the ", insert_count, " inserts"));
  }
  if (index < 0) {
    return ValidateSupersededBy(what, change.edge_id, change.status, change.superseded_by);
  }
  if (change.status != EdgeStatus::kSuperseded || change.superseded_by != 0) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what,
            ": superseded_by_insert is for a superseded status without superseded_by"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateCommit(const AtlasDb::EdgeCommit& commit) {
  for (const EdgeRecord& edge : commit.insert) ATLAS_STORAGE_RETURN_IF_ERROR(ValidateNewEdge(edge));
  for (const AtlasDb::EdgeCommit::StatusChange& change : commit.status_changes) {
    ATLAS_STORAGE_RETURN_IF_ERROR(ValidateCommitChange(change, commit.insert.size()));
  }
  return absl::OkStatus();
}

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

absl::Status ValidateJobKind(std::string_view what, JobKind kind) {
  if (IsKnownJobKind(kind)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      Cat("storage: ", what, ": unknown kind ", static_cast<int>(kind)));
}

absl::Status ValidateJobState(uint64_t job_id, JobState state) {
  if (IsKnownJobState(state)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      Cat("storage: update job ", job_id, ": unknown state ", static_cast<int>(state)));
}

absl::Status EdgeEndNotFound(std::string_view what, std::string_view submap_id, uint32_t version) {
  if (version == 0) {
    return absl::NotFoundError(Cat("storage: ", what, ": submap '", submap_id, "' not found"));
  }
  return absl::NotFoundError(
      Cat("storage: ", what, ": submap '", submap_id, "' version ", version, " not found"));
}

absl::Status EdgeNotFoundError(std::string_view what, int64_t edge_id) {
  return absl::NotFoundError(Cat("storage: ", what, ": edge ", edge_id, " not found"));
}

absl::Status StaleVersionError(std::string_view submap_id, uint32_t latest, uint32_t expected) {
  const std::string now = latest == 0 ? std::string("was deleted") : Cat("is at version ", latest);
  return absl::AbortedError(Cat("storage: commit edges: submap '", submap_id, "' ", now,
                                ", not version ", expected,
                                " as the job saw it; nothing was written"));
}

absl::Status ForeignSubmapError(const SubmapRecord& submap, std::string_view owner) {
  return absl::AlreadyExistsError(Cat("storage: insert submap '", submap.submap_id,
                                      "': the id belongs to robot '", owner, "', not '",
                                      submap.robot_id, "'"));
}

absl::Status NewerSchemaError(int found) {
  return absl::FailedPreconditionError(
      Cat("storage: database schema version ", found, " is newer than this build supports (",
          AtlasDb::kSchemaVersion, "); run a newer octoatlas or restore an older database"));
}

absl::Status SubmapVersionNotFound(std::string_view submap_id, uint32_t version) {
  if (version == 0) {
    return absl::NotFoundError(Cat("storage: submap '", submap_id, "' not found"));
  }
  return absl::NotFoundError(
      Cat("storage: submap '", submap_id, "' version ", version, " not found"));
}

absl::Status SubmapIdNotFound(std::string_view what, std::string_view submap_id) {
  return absl::NotFoundError(Cat("storage: ", what, " '", submap_id, "': submap not found"));
}

}  // namespace atlas::storage::internal
