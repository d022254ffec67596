// Translation between the atlas.v1 proto messages, storage records and alignment types. Only
// this file (and its .cc) knows all three vocabularies; it also validates what arrives on the
// wire (rigid, finite transforms; valid boxes; known formats).
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/server/graph_model.h"
#include "atlas/storage/records.h"
#include "atlas/v1/atlas.pb.h"

namespace atlas::server {

// INVALID_ARGUMENT (naming `field`) unless m has 16 finite numbers forming a rigid transform.
absl::StatusOr<Eigen::Matrix4d> RigidMatrixFromProto(const v1::Matrix4& m,
                                                     const std::string& field);
v1::Matrix4 MatrixToProto(const Eigen::Matrix4d& m);
alignment::Transform TransformFromMatrix(const Eigen::Matrix4d& m);

// INVALID_ARGUMENT (naming `field`) for a missing corner, NaN / infinite values or min > max.
absl::StatusOr<alignment::Box> BoxFromProto(const v1::Box& box, const std::string& field);
v1::Box BoxToProto(const storage::AxisBox& box);
storage::AxisBox AxisBoxFromBox(const alignment::Box& box);
alignment::Box BoxFromAxisBox(const storage::AxisBox& box);

// INVALID_ARGUMENT for OCTREE_FORMAT_UNSPECIFIED or an unknown value (naming `field`).
absl::StatusOr<storage::OctreeFileFormat> FileFormatFromProto(v1::OctreeFormat format,
                                                              const std::string& field);
v1::OctreeFormat FileFormatToProto(storage::OctreeFileFormat format);
alignment::OctreeFormat CodecFormat(storage::OctreeFileFormat format);

// Fills the hint fields of `submap` (kind, reference id, transform). An unset hint means
// unknown. INVALID_ARGUMENT for a non-rigid transform or an empty reference id.
absl::Status ApplyPoseHint(const v1::PoseHint& hint, storage::SubmapRecord* submap);
v1::PoseHint PoseHintToProto(const storage::SubmapRecord& submap);

v1::SubmapInfo SubmapInfoToProto(const storage::SubmapRecord& submap,
                                 const std::string& component_id);
v1::Job JobToProto(const storage::JobRecord& job);
v1::EdgeStatus EdgeStatusToProto(storage::EdgeStatus status);
// Every field; information is left empty when unknown (all zero). `suspect` (the graph's entry
// for the edge, or null) turns the status into SUSPECT with its residuals.
v1::GraphEdge EdgeToProto(const storage::EdgeRecord& edge,
                          const storage::SuspectEdge* suspect = nullptr);
v1::Component ComponentToProto(const GraphModel::ComponentInfo& component);
// Nodes (pose = T_component_submap), edges and components; the DOT text is not filled.
v1::GetGraphResponse GraphToProto(const GraphModel& graph);

}  // namespace atlas::server
