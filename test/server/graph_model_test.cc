#include "atlas/server/graph_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "atlas/client/graph_render.h"
#include "atlas/common/printable.h"
#include "atlas/server/dot_writer.h"

namespace atlas::server {
namespace {

storage::SubmapRecord Submap(const std::string& id, const std::string& robot = "r") {
  storage::SubmapRecord s;
  s.submap_id = id;
  s.robot_id = robot;
  s.version = 1;
  return s;
}

storage::EdgeRecord Edge(const std::string& from, const std::string& to,
                         const Eigen::Isometry3d& T_from_to,
                         storage::EdgeStatus status = storage::EdgeStatus::kAccepted) {
  storage::EdgeRecord e;
  e.from_submap_id = from;
  e.to_submap_id = to;
  e.T_from_to = T_from_to.matrix();
  e.method = "relative";
  e.status = status;
  return e;
}

Eigen::Isometry3d Pose(double yaw, double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

TEST(GraphModelTest, ComponentsAnchorsAndPoses) {
  const Eigen::Isometry3d T_a_b = Pose(0.5, 1, 2, 0);
  const Eigen::Isometry3d T_c_b = Pose(-0.3, 0, 4, 1);  // edge stored c -> b: walked backwards
  std::vector<storage::EdgeRecord> edges = {
      Edge("a", "b", T_a_b), Edge("c", "b", T_c_b),
      Edge("d", "a", Pose(0, 9, 9, 9), storage::EdgeStatus::kRejected)};
  const GraphModel graph =
      BuildGraphModel({Submap("a"), Submap("b"), Submap("c"), Submap("d", "q")}, edges);

  ASSERT_EQ(graph.components.size(), 2u);
  EXPECT_EQ(graph.components[0].component_id, "a");
  EXPECT_EQ(graph.components[0].anchor_submap_id, "a");
  EXPECT_EQ(graph.components[0].submap_ids, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(graph.components[1].component_id, "d");  // the rejected edge does not join
  EXPECT_EQ(graph.Largest()->component_id, "a");

  EXPECT_EQ(graph.FindNode("c")->component_id, "a");
  EXPECT_TRUE(graph.FindNode("a")->T_component_submap.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(graph.FindNode("b")->T_component_submap.isApprox(T_a_b, 1e-12));
  // T_a_c = T_a_b * T_b_c = T_a_b * inv(T_c_b)
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(T_a_b * T_c_b.inverse(), 1e-12));
  EXPECT_EQ(graph.FindNode("zzz"), nullptr);
}

TEST(GraphModelTest, AnchorIsEarliestUploadEvenWhenEdgesPointAtIt) {
  // "b" uploaded first, the edge goes a -> b: the component frame is still b's.
  const Eigen::Isometry3d T_a_b = Pose(1.0, 3, 0, 0);
  const GraphModel graph = BuildGraphModel({Submap("b"), Submap("a")}, {Edge("a", "b", T_a_b)});
  ASSERT_EQ(graph.components.size(), 1u);
  EXPECT_EQ(graph.components[0].anchor_submap_id, "b");
  EXPECT_TRUE(graph.FindNode("a")->T_component_submap.isApprox(T_a_b.inverse(), 1e-12));
}

TEST(GraphModelTest, LargestPrefersMoreSubmapsThenEarliest) {
  const GraphModel graph = BuildGraphModel({Submap("x"), Submap("y"), Submap("z")},
                                           {Edge("y", "z", Eigen::Isometry3d::Identity())});
  EXPECT_EQ(graph.Largest()->anchor_submap_id, "y");
  const GraphModel singles = BuildGraphModel({Submap("x"), Submap("y")}, {});
  EXPECT_EQ(singles.Largest()->anchor_submap_id, "x");
  EXPECT_EQ(BuildGraphModel({}, {}).Largest(), nullptr);
}

TEST(GraphModelTest, EdgesToMissingSubmapsAreIgnored) {
  const GraphModel graph =
      BuildGraphModel({Submap("a")}, {Edge("a", "ghost", Eigen::Isometry3d::Identity())});
  EXPECT_EQ(graph.components.size(), 1u);
  EXPECT_EQ(graph.edges.size(), 1u);
}

TEST(DotWriterTest, ClustersNodesAndEdges) {
  storage::EdgeRecord rejected =
      Edge("c", "a", Eigen::Isometry3d::Identity(), storage::EdgeStatus::kRejected);
  rejected.method = "yaw\"search";
  rejected.scores["fitness"] = 0.25;
  const GraphModel graph =
      BuildGraphModel({Submap("a"), Submap("b", "r2"), Submap("c")},
                      {Edge("a", "b", Eigen::Isometry3d::Identity()), rejected});
  const std::string dot = WriteDot(graph);
  EXPECT_EQ(dot.rfind("digraph atlas {", 0), 0u);
  EXPECT_NE(dot.find("subgraph cluster_0"), std::string::npos);
  EXPECT_NE(dot.find("subgraph cluster_1"), std::string::npos);
  EXPECT_EQ(dot.find("subgraph cluster_2"), std::string::npos);
  EXPECT_NE(dot.find("\"a\" -> \"b\" [label=\"relative\"]"), std::string::npos) << dot;
  EXPECT_NE(dot.find("style=dashed"), std::string::npos);
  EXPECT_NE(dot.find("yaw\\\"search"), std::string::npos) << dot;  // quote escaped
  EXPECT_NE(dot.find("fitness=0.25"), std::string::npos);
  EXPECT_NE(dot.find("robot r2, v1"), std::string::npos);
  EXPECT_EQ(dot.back(), '\n');
}

TEST(DotWriterTest, IdsWithControlCharactersAreEscapedAndTheGraphStillRenders) {
  // Stored before such ids were refused: a NUL, an ESC, a CR and a backslash.
  const std::string nul("a\0b", 3);
  const GraphModel graph =
      BuildGraphModel({Submap(nul), Submap("\x1b[31mred", "robot\r"), Submap("back\\slash")},
                      {Edge(nul, "\x1b[31mred", Eigen::Isometry3d::Identity())});
  const std::string dot = WriteDot(graph);
  for (const char c : dot) {
    EXPECT_TRUE(c == '\n' || !common::IsControlChar(c)) << static_cast<int>(c);
  }
  EXPECT_NE(dot.find("a\\\\x00b"), std::string::npos) << dot;  // DOT source: a\\x00b
  auto svg = client::RenderDot(dot, client::GraphImageFormat::kSvg);
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_NE(svg->find("a\\x00b"), std::string::npos);  // shown as a\x00b
  EXPECT_NE(svg->find("back\\\\slash"), std::string::npos);
}

}  // namespace
}  // namespace atlas::server
