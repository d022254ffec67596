#include "atlas/server/conversions.h"

#include <array>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace atlas::server {

absl::StatusOr<Eigen::Matrix4d> RigidMatrixFromProto(const v1::Matrix4& m,
                                                     const std::string& field) {
  if (m.m_size() != 16) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must have 16 numbers (4x4 row-major), got ", m.m_size()));
  }
  std::array<double, 16> values{};
  for (int i = 0; i < 16; ++i) {
    if (!std::isfinite(m.m(i))) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, " has a non-finite number at index ", i));
    }
    values[i] = m.m(i);
  }
  const Eigen::Matrix4d matrix = alignment::MatrixFromRowMajor(values);
  if (!alignment::IsRigidTransform(matrix)) {
    return absl::InvalidArgumentError(absl::StrCat(
        field,
        " is not a rigid transform (needs an orthonormal rotation with det +1 and last "
        "row 0 0 0 1)"));
  }
  return matrix;
}

v1::Matrix4 MatrixToProto(const Eigen::Matrix4d& m) {
  v1::Matrix4 out;
  for (double value : alignment::RowMajorFromMatrix(m)) out.add_m(value);
  return out;
}

alignment::Transform TransformFromMatrix(const Eigen::Matrix4d& m) {
  alignment::Transform t = alignment::Transform::Identity();
  t.matrix() = m;
  return t;
}

absl::StatusOr<alignment::Box> BoxFromProto(const v1::Box& box, const std::string& field) {
  if (!box.has_min() || !box.has_max()) {
    return absl::InvalidArgumentError(absl::StrCat(field, " needs both min and max"));
  }
  const Eigen::Vector3d min(box.min().x(), box.min().y(), box.min().z());
  const Eigen::Vector3d max(box.max().x(), box.max().y(), box.max().z());
  if (!min.allFinite() || !max.allFinite()) {
    return absl::InvalidArgumentError(absl::StrCat(field, " has a NaN or infinite coordinate"));
  }
  static const char* kAxes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    if (min[axis] > max[axis]) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": min.", kAxes[axis], " (", min[axis],
                                                     ") > max.", kAxes[axis], " (", max[axis],
                                                     ")"));
    }
  }
  return alignment::Box::FromCorners(min, max);
}

v1::Box BoxToProto(const storage::AxisBox& box) {
  v1::Box out;
  out.mutable_min()->set_x(box.min.x());
  out.mutable_min()->set_y(box.min.y());
  out.mutable_min()->set_z(box.min.z());
  out.mutable_max()->set_x(box.max.x());
  out.mutable_max()->set_y(box.max.y());
  out.mutable_max()->set_z(box.max.z());
  return out;
}

storage::AxisBox AxisBoxFromBox(const alignment::Box& box) {
  storage::AxisBox out;
  out.min = box.min;
  out.max = box.max;
  return out;
}

alignment::Box BoxFromAxisBox(const storage::AxisBox& box) {
  return alignment::Box::FromCorners(box.min, box.max);
}

absl::StatusOr<storage::OctreeFileFormat> FileFormatFromProto(v1::OctreeFormat format,
                                                              const std::string& field) {
  switch (format) {
    case v1::OCTREE_FORMAT_BT:
      return storage::OctreeFileFormat::kBt;
    case v1::OCTREE_FORMAT_OT:
      return storage::OctreeFileFormat::kOt;
    case v1::OCTREE_FORMAT_UNSPECIFIED:
      return absl::InvalidArgumentError(absl::StrCat(field, " must be set (BT or OT)"));
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, " has unknown value ", static_cast<int>(format)));
  }
}

v1::OctreeFormat FileFormatToProto(storage::OctreeFileFormat format) {
  return format == storage::OctreeFileFormat::kOt ? v1::OCTREE_FORMAT_OT : v1::OCTREE_FORMAT_BT;
}

alignment::OctreeFormat CodecFormat(storage::OctreeFileFormat format) {
  return format == storage::OctreeFileFormat::kOt ? alignment::OctreeFormat::kFull
                                                  : alignment::OctreeFormat::kBinary;
}

absl::Status ApplyPoseHint(const v1::PoseHint& hint, storage::SubmapRecord* submap) {
  submap->hint_reference_id.clear();
  submap->hint_transform = Eigen::Matrix4d::Identity();
  switch (hint.hint_case()) {
    case v1::PoseHint::kRelative: {
      if (hint.relative().reference_submap_id().empty()) {
        return absl::InvalidArgumentError("pose.relative.reference_submap_id must not be empty");
      }
      auto matrix = RigidMatrixFromProto(hint.relative().t_reference_submap(),
                                         "pose.relative.t_reference_submap");
      if (!matrix.ok()) return matrix.status();
      submap->hint_kind = storage::PoseHintKind::kRelative;
      submap->hint_reference_id = hint.relative().reference_submap_id();
      submap->hint_transform = *matrix;
      return absl::OkStatus();
    }
    case v1::PoseHint::kOdometry: {
      auto matrix =
          RigidMatrixFromProto(hint.odometry().t_odom_submap(), "pose.odometry.t_odom_submap");
      if (!matrix.ok()) return matrix.status();
      submap->hint_kind = storage::PoseHintKind::kOdometry;
      submap->hint_transform = *matrix;
      return absl::OkStatus();
    }
    case v1::PoseHint::kUnknown:
    case v1::PoseHint::HINT_NOT_SET:
    default:
      submap->hint_kind = storage::PoseHintKind::kUnknown;
      return absl::OkStatus();
  }
}

v1::PoseHint PoseHintToProto(const storage::SubmapRecord& submap) {
  v1::PoseHint out;
  switch (submap.hint_kind) {
    case storage::PoseHintKind::kRelative:
      out.mutable_relative()->set_reference_submap_id(submap.hint_reference_id);
      *out.mutable_relative()->mutable_t_reference_submap() = MatrixToProto(submap.hint_transform);
      break;
    case storage::PoseHintKind::kOdometry:
      *out.mutable_odometry()->mutable_t_odom_submap() = MatrixToProto(submap.hint_transform);
      break;
    case storage::PoseHintKind::kUnknown:
    default:
      out.mutable_unknown();
      break;
  }
  return out;
}

v1::SubmapInfo SubmapInfoToProto(const storage::SubmapRecord& submap,
                                 const std::string& component_id) {
  v1::SubmapInfo out;
  out.set_submap_id(submap.submap_id);
  out.set_robot_id(submap.robot_id);
  out.set_version(submap.version);
  out.set_format(FileFormatToProto(submap.format));
  out.set_resolution(submap.resolution);
  out.set_node_count(submap.node_count);
  out.set_byte_size(submap.byte_size);
  *out.mutable_bounding_box() = BoxToProto(submap.bounding_box);
  out.set_component_id(component_id);
  out.set_uploaded_unix_ms(submap.uploaded_unix_ms);
  *out.mutable_pose_hint() = PoseHintToProto(submap);
  return out;
}

v1::Job JobToProto(const storage::JobRecord& job) {
  v1::Job out;
  out.set_job_id(job.job_id);
  out.set_submap_id(job.submap_id);
  out.set_version(job.version);
  switch (job.state) {
    case storage::JobState::kQueued:
      out.set_state(v1::JOB_STATE_QUEUED);
      break;
    case storage::JobState::kRunning:
      out.set_state(v1::JOB_STATE_RUNNING);
      break;
    case storage::JobState::kDone:
      out.set_state(v1::JOB_STATE_DONE);
      break;
    case storage::JobState::kFailed:
      out.set_state(v1::JOB_STATE_FAILED);
      break;
  }
  out.set_stage(job.stage);
  out.set_reason(job.reason);
  out.set_created_unix_ms(job.created_unix_ms);
  out.set_updated_unix_ms(job.updated_unix_ms);
  out.set_kind(job.kind == storage::JobKind::kRealign ? v1::JOB_KIND_REALIGN : v1::JOB_KIND_UPLOAD);
  out.set_owner_node(job.owner_node);
  out.set_lease_expiry_unix_ms(job.lease_expiry_unix_ms);
  return out;
}

v1::EdgeStatus EdgeStatusToProto(storage::EdgeStatus status) {
  switch (status) {
    case storage::EdgeStatus::kAccepted:
      return v1::EDGE_STATUS_ACCEPTED;
    case storage::EdgeStatus::kRejected:
      return v1::EDGE_STATUS_REJECTED;
    case storage::EdgeStatus::kSuperseded:
      return v1::EDGE_STATUS_SUPERSEDED;
    case storage::EdgeStatus::kUnverified:
      return v1::EDGE_STATUS_UNVERIFIED;
  }
  return v1::EDGE_STATUS_UNSPECIFIED;
}

v1::GraphEdge EdgeToProto(const storage::EdgeRecord& edge, const storage::SuspectEdge* suspect) {
  v1::GraphEdge out;
  out.set_edge_id(edge.edge_id);
  out.set_from_submap_id(edge.from_submap_id);
  out.set_from_version(edge.from_version);
  out.set_to_submap_id(edge.to_submap_id);
  out.set_to_version(edge.to_version);
  *out.mutable_transform() = MatrixToProto(edge.T_from_to);
  out.set_method(edge.method);
  for (const auto& [name, value] : edge.scores) (*out.mutable_scores())[name] = value;
  out.set_status(EdgeStatusToProto(edge.status));
  out.set_pinned(edge.pinned);
  if (!edge.information.isZero()) {
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 6; ++col) out.add_information(edge.information(row, col));
    }
  }
  out.set_superseded_by(edge.superseded_by);
  out.set_created_unix_ms(edge.created_unix_ms);
  if (suspect != nullptr) {
    out.set_status(v1::EDGE_STATUS_SUSPECT);
    out.set_suspect_rotation_deg(suspect->rotation_deg);
    out.set_suspect_translation_m(suspect->translation_m);
  }
  return out;
}

v1::Component ComponentToProto(const GraphModel::ComponentInfo& component) {
  v1::Component out;
  out.set_component_id(component.component_id);
  out.set_anchor_submap_id(component.anchor_submap_id);
  out.set_anchor_pinned(component.anchor_pinned);
  out.set_poses_optimised(component.poses_optimised);
  for (const auto& id : component.submap_ids) out.add_submap_ids(id);
  return out;
}

v1::GetGraphResponse GraphToProto(const GraphModel& graph) {
  v1::GetGraphResponse out;
  for (const auto& node : graph.nodes) {
    v1::GraphNode* added = out.add_nodes();
    added->set_submap_id(node.submap.submap_id);
    added->set_robot_id(node.submap.robot_id);
    added->set_version(node.submap.version);
    added->set_component_id(node.component_id);
    *added->mutable_pose() = MatrixToProto(node.T_component_submap.matrix());
    added->set_pose_optimised(node.pose_optimised);
  }
  out.set_pose_version(graph.pose_version);
  for (const auto& edge : graph.edges) {
    *out.add_edges() = EdgeToProto(edge, graph.SuspectOf(edge.edge_id));
  }
  for (const auto& component : graph.components) {
    *out.add_components() = ComponentToProto(component);
  }
  return out;
}

}  // namespace atlas::server
