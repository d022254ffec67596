#include "atlas/server/hint_edges.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace atlas::server {
namespace {

Eigen::Isometry3d Pose(double yaw, double x, double y) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, 0));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

storage::SubmapRecord Odometry(const std::string& id, const std::string& robot,
                               const Eigen::Isometry3d& T_odom_submap) {
  storage::SubmapRecord s;
  s.submap_id = id;
  s.robot_id = robot;
  s.hint_kind = storage::PoseHintKind::kOdometry;
  s.hint_transform = T_odom_submap.matrix();
  return s;
}

TEST(HintEdgesTest, RelativeEdgeFromReference) {
  storage::SubmapRecord ref;
  ref.submap_id = "ref";
  ref.robot_id = "a";
  storage::SubmapRecord rel;
  rel.submap_id = "rel";
  rel.robot_id = "b";
  rel.hint_kind = storage::PoseHintKind::kRelative;
  rel.hint_reference_id = "ref";
  rel.hint_transform = Pose(0.2, 1, 2).matrix();
  const auto edges = OwnHintEdges({ref, rel}, 1);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].from_submap_id, "ref");
  EXPECT_EQ(edges[0].to_submap_id, "rel");
  EXPECT_EQ(edges[0].method, "relative");
  EXPECT_TRUE(edges[0].T_from_to.isApprox(rel.hint_transform));
  // A missing reference gives no edge.
  EXPECT_TRUE(OwnHintEdges({rel}, 0).empty());
}

TEST(HintEdgesTest, OdometryLinksThePreviousOdometrySubmapOfTheSameRobot) {
  const Eigen::Isometry3d T_odom_1 = Pose(0.1, 1, 0);
  const Eigen::Isometry3d T_odom_3 = Pose(0.9, 4, 2);
  storage::SubmapRecord unknown;
  unknown.submap_id = "u";
  unknown.robot_id = "r";
  const std::vector<storage::SubmapRecord> submaps = {Odometry("s1", "r", T_odom_1),
                                                      Odometry("other", "q", Pose(0, 0, 0)),
                                                      unknown, Odometry("s3", "r", T_odom_3)};
  EXPECT_TRUE(OwnHintEdges(submaps, 0).empty());  // first of its robot
  const auto edges = OwnHintEdges(submaps, 3);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0].from_submap_id, "s1");  // skips the other robot and the unknown one
  EXPECT_EQ(edges[0].to_submap_id, "s3");
  EXPECT_EQ(edges[0].method, "odometry");
  EXPECT_TRUE(edges[0].T_from_to.isApprox((T_odom_1.inverse() * T_odom_3).matrix(), 1e-12));

  // s3 follows s1 (the unknown pose of the same robot in between is no odometry link).
  EXPECT_EQ(OdometrySuccessor(submaps, 0), 3);
  EXPECT_EQ(OdometrySuccessor(submaps, 1), -1);  // the other robot's only submap
  EXPECT_EQ(OdometrySuccessor(submaps, 2), -1);  // an unknown pose has no odometry successor
  EXPECT_EQ(OdometrySuccessor(submaps, 3), -1);
}

TEST(HintEdgesTest, GivenMethodsAreTheHintsAndTheAdminsLinks) {
  EXPECT_TRUE(IsGivenEdgeMethod("relative"));
  EXPECT_TRUE(IsGivenEdgeMethod("odometry"));
  EXPECT_TRUE(IsGivenEdgeMethod("manual"));
  EXPECT_FALSE(IsGivenEdgeMethod("default"));
  EXPECT_FALSE(IsGivenEdgeMethod("refine:default"));
}

}  // namespace
}  // namespace atlas::server
