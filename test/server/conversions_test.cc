#include "atlas/server/conversions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace atlas::server {
namespace {

v1::Matrix4 ProtoOf(const Eigen::Matrix4d& m) { return MatrixToProto(m); }

TEST(ConversionsTest, RigidMatrixRoundTrips) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  t.translation() << 1, -2, 3;
  auto back = RigidMatrixFromProto(ProtoOf(t.matrix()), "m");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->isApprox(t.matrix(), 1e-12));
  // Row-major on the wire: the translation x is element 3.
  EXPECT_DOUBLE_EQ(ProtoOf(t.matrix()).m(3), 1.0);
}

TEST(ConversionsTest, NonRigidNaNAndShortMatricesAreRejected) {
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity() * 2.0;
  scaled(3, 3) = 1.0;
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(0, 0) = -1.0;
  Eigen::Matrix4d projective = Eigen::Matrix4d::Identity();
  projective(3, 0) = 0.5;
  for (const Eigen::Matrix4d& m : {scaled, nan, mirror, projective}) {
    auto result = RigidMatrixFromProto(ProtoOf(m), "pose.t");
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(result.status().message().find("pose.t"), std::string::npos);
  }
  v1::Matrix4 short_matrix;
  for (int i = 0; i < 12; ++i) short_matrix.add_m(0.0);
  EXPECT_FALSE(RigidMatrixFromProto(short_matrix, "m").ok());
}

v1::Box MakeBox(double x0, double y0, double z0, double x1, double y1, double z1) {
  v1::Box box;
  box.mutable_min()->set_x(x0);
  box.mutable_min()->set_y(y0);
  box.mutable_min()->set_z(z0);
  box.mutable_max()->set_x(x1);
  box.mutable_max()->set_y(y1);
  box.mutable_max()->set_z(z1);
  return box;
}

TEST(ConversionsTest, BoxValidation) {
  auto ok = BoxFromProto(MakeBox(-1, -2, -3, 1, 2, 3), "box");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->min, Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(ok->max, Eigen::Vector3d(1, 2, 3));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto inverted = BoxFromProto(MakeBox(0, 0, 2, 1, 1, 1), "box");
  ASSERT_FALSE(inverted.ok());
  EXPECT_NE(inverted.status().message().find("min.z"), std::string::npos);
  EXPECT_FALSE(BoxFromProto(MakeBox(nan, 0, 0, 1, 1, 1), "box").ok());
  EXPECT_FALSE(BoxFromProto(MakeBox(0, 0, 0, inf, 1, 1), "box").ok());
  EXPECT_FALSE(BoxFromProto(v1::Box(), "box").ok());
}

TEST(ConversionsTest, FormatsAndHints) {
  EXPECT_FALSE(FileFormatFromProto(v1::OCTREE_FORMAT_UNSPECIFIED, "f").ok());
  EXPECT_EQ(*FileFormatFromProto(v1::OCTREE_FORMAT_OT, "f"), storage::OctreeFileFormat::kOt);
  EXPECT_EQ(CodecFormat(storage::OctreeFileFormat::kBt), alignment::OctreeFormat::kBinary);

  v1::PoseHint hint;
  hint.mutable_relative()->set_reference_submap_id("ref");
  *hint.mutable_relative()->mutable_t_reference_submap() = ProtoOf(Eigen::Matrix4d::Identity());
  storage::SubmapRecord record;
  ASSERT_TRUE(ApplyPoseHint(hint, &record).ok());
  EXPECT_EQ(record.hint_kind, storage::PoseHintKind::kRelative);
  EXPECT_EQ(record.hint_reference_id, "ref");
  EXPECT_EQ(PoseHintToProto(record).relative().reference_submap_id(), "ref");

  v1::PoseHint bad;
  Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity() * 3.0;
  scaled(3, 3) = 1;
  *bad.mutable_odometry()->mutable_t_odom_submap() = ProtoOf(scaled);
  EXPECT_EQ(ApplyPoseHint(bad, &record).code(), absl::StatusCode::kInvalidArgument);

  v1::PoseHint unset;
  ASSERT_TRUE(ApplyPoseHint(unset, &record).ok());
  EXPECT_EQ(record.hint_kind, storage::PoseHintKind::kUnknown);
}

TEST(ConversionsTest, EdgesCarryEveryFieldAndStatus) {
  storage::EdgeRecord edge;
  edge.edge_id = 42;
  edge.from_submap_id = "a";
  edge.from_version = 2;
  edge.to_submap_id = "b";
  edge.to_version = 5;
  edge.T_from_to(1, 3) = 7.5;
  edge.method = "default";
  edge.scores["verification_score"] = 0.75;
  edge.pinned = true;
  edge.information(0, 0) = 3.0;
  edge.information(5, 4) = -1.5;
  edge.superseded_by = 9;
  edge.created_unix_ms = 1234;
  edge.status = storage::EdgeStatus::kSuperseded;
  const v1::GraphEdge out = EdgeToProto(edge);
  EXPECT_EQ(out.edge_id(), 42);
  EXPECT_EQ(out.from_submap_id(), "a");
  EXPECT_EQ(out.from_version(), 2u);
  EXPECT_EQ(out.to_submap_id(), "b");
  EXPECT_EQ(out.to_version(), 5u);
  EXPECT_DOUBLE_EQ(out.transform().m(7), 7.5);  // row 1, column 3
  EXPECT_EQ(out.method(), "default");
  EXPECT_DOUBLE_EQ(out.scores().at("verification_score"), 0.75);
  EXPECT_TRUE(out.pinned());
  ASSERT_EQ(out.information_size(), 36);
  EXPECT_DOUBLE_EQ(out.information(0), 3.0);
  EXPECT_DOUBLE_EQ(out.information(5 * 6 + 4), -1.5);  // row-major
  EXPECT_EQ(out.superseded_by(), 9);
  EXPECT_EQ(out.created_unix_ms(), 1234);
  EXPECT_EQ(out.status(), v1::EDGE_STATUS_SUPERSEDED);

  edge.information.setZero();
  EXPECT_EQ(EdgeToProto(edge).information_size(), 0);  // unknown: empty, not 36 zeros
  edge.status = storage::EdgeStatus::kAccepted;
  EXPECT_EQ(EdgeToProto(edge).status(), v1::EDGE_STATUS_ACCEPTED);
  edge.status = storage::EdgeStatus::kRejected;
  EXPECT_EQ(EdgeToProto(edge).status(), v1::EDGE_STATUS_REJECTED);
  edge.status = storage::EdgeStatus::kUnverified;
  EXPECT_EQ(EdgeToProto(edge).status(), v1::EDGE_STATUS_UNVERIFIED);
}

TEST(ConversionsTest, GraphComponentsAndJobKinds) {
  storage::SubmapRecord a;
  a.submap_id = "a";
  a.robot_id = "r";
  a.version = 3;
  storage::SubmapRecord b = a;
  b.submap_id = "b";
  storage::EdgeRecord edge;
  edge.from_submap_id = "a";
  edge.to_submap_id = "b";
  edge.T_from_to(0, 3) = 2.0;
  const GraphModel model = BuildGraphModel({a, b}, {edge}, {{"b", 1}});
  const v1::GetGraphResponse graph = GraphToProto(model);
  ASSERT_EQ(graph.nodes_size(), 2);
  EXPECT_EQ(graph.nodes(0).submap_id(), "a");
  EXPECT_EQ(graph.nodes(0).version(), 3u);
  EXPECT_EQ(graph.nodes(0).component_id(), "b");
  EXPECT_DOUBLE_EQ(graph.nodes(0).pose().m(3), -2.0);
  ASSERT_EQ(graph.edges_size(), 1);
  ASSERT_EQ(graph.components_size(), 1);
  EXPECT_EQ(graph.components(0).anchor_submap_id(), "b");
  EXPECT_TRUE(graph.components(0).anchor_pinned());
  EXPECT_EQ(graph.components(0).submap_ids_size(), 2);
  EXPECT_TRUE(graph.dot().empty());

  storage::JobRecord job;
  job.kind = storage::JobKind::kRealign;
  EXPECT_EQ(JobToProto(job).kind(), v1::JOB_KIND_REALIGN);
  job.kind = storage::JobKind::kUpload;
  EXPECT_EQ(JobToProto(job).kind(), v1::JOB_KIND_UPLOAD);
}

}  // namespace
}  // namespace atlas::server
