#include "validation.h"

#include <cmath>

#include "str_cat.h"

namespace atlas::storage::internal {

bool IsKnownEdgeStatus(EdgeStatus status) {
  switch (status) {
    case EdgeStatus::kAccepted:
    case EdgeStatus::kRejected:
    case EdgeStatus::kSuperseded:
    case EdgeStatus::kUnverified:
      return true;
  }
  return false;
}

bool IsKnownJobState(JobState state) {
  switch (state) {
    case JobState::kQueued:
    case JobState::kRunning:
    case JobState::kDone:
    case JobState::kFailed:
      return true;
  }
  return false;
}

bool IsKnownJobKind(JobKind kind) {
  switch (kind) {
    case JobKind::kUpload:
    case JobKind::kRealign:
      return true;
  }
  return false;
}

absl::Status ValidateSubmap(const SubmapRecord& submap) {
  const auto invalid = [&submap](std::string_view why) {
    return absl::InvalidArgumentError(
        Cat("storage: insert submap '", submap.submap_id, "': ", why));
  };
  if (submap.submap_id.empty()) return invalid("empty submap id");
  if (submap.robot_id.empty()) return invalid("empty robot id");
  if (submap.format != OctreeFileFormat::kBt && submap.format != OctreeFileFormat::kOt) {
    return invalid(Cat("unknown format ", static_cast<int>(submap.format)));
  }
  if (!std::isfinite(submap.resolution) || submap.resolution <= 0.0) {
    return invalid(Cat("resolution ", submap.resolution, " is not positive"));
  }
  if (!submap.bounding_box.min.allFinite() || !submap.bounding_box.max.allFinite()) {
    return invalid("bounding box is not finite");
  }
  switch (submap.hint_kind) {
    case PoseHintKind::kUnknown:
    case PoseHintKind::kOdometry:
      break;
    case PoseHintKind::kRelative:
      if (submap.hint_reference_id.empty()) return invalid("relative hint without reference id");
      break;
    default:
      return invalid(Cat("unknown hint kind ", static_cast<int>(submap.hint_kind)));
  }
  if (!submap.hint_transform.allFinite()) return invalid("hint transform is not finite");
  return absl::OkStatus();
}

absl::Status ValidateEdge(const EdgeRecord& edge) {
  const auto invalid = [&edge](std::string_view why) {
    return absl::InvalidArgumentError(Cat("storage: insert edge '", edge.from_submap_id, "' -> '",
                                          edge.to_submap_id, "': ", why));
  };
  if (edge.from_submap_id.empty() || edge.to_submap_id.empty()) return invalid("empty submap id");
  if (edge.from_submap_id == edge.to_submap_id) return invalid("both ends are the same submap");
  if (!IsKnownEdgeStatus(edge.status)) {
    return invalid(Cat("unknown status ", static_cast<int>(edge.status)));
  }
  if (!edge.T_from_to.allFinite()) return invalid("transform is not finite");
  if (!edge.information.allFinite()) return invalid("information matrix is not finite");
  return absl::OkStatus();
}

absl::Status ValidateSupersededBy(std::string_view what, int64_t edge_id, EdgeStatus status,
                                  int64_t superseded_by) {
  if (status == EdgeStatus::kSuperseded) {
    if (superseded_by <= 0) {
      return absl::InvalidArgumentError(
          Cat("storage: ", what, ": a superseded edge must name the edge that replaced it"));
    }
    if (superseded_by == edge_id) {
      return absl::InvalidArgumentError(
          Cat("storage: ", what, ": edge ", edge_id, " cannot supersede itself"));
    }
  } else if (superseded_by != 0) {
    return absl::InvalidArgumentError(Cat("storage: ", what, ": superseded_by ", superseded_by,
                                          " given for a status other than superseded"));
  }
  return absl::OkStatus();
}

}  // namespace atlas::storage::internal
