#include "atlas/server/graph_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "atlas/client/graph_render.h"
#include "atlas/common/printable.h"
#include "atlas/server/dot_writer.h"
#include "atlas/server/edge_quality.h"

namespace atlas::server {
namespace {

using storage::EdgeStatus;

storage::SubmapRecord Submap(const std::string& id, const std::string& robot = "r") {
  storage::SubmapRecord s;
  s.submap_id = id;
  s.robot_id = robot;
  s.version = 1;
  return s;
}

storage::EdgeRecord Edge(const std::string& from, const std::string& to,
                         const Eigen::Isometry3d& T_from_to,
                         EdgeStatus status = EdgeStatus::kAccepted) {
  static int64_t next_id = 1;
  storage::EdgeRecord e;
  e.edge_id = next_id++;
  e.from_submap_id = from;
  e.to_submap_id = to;
  e.T_from_to = T_from_to.matrix();
  e.method = "relative";
  e.status = status;
  return e;
}

// An alignment edge that passed verification with `verification` score.
storage::EdgeRecord Aligned(const std::string& from, const std::string& to,
                            const Eigen::Isometry3d& T_from_to, double verification) {
  storage::EdgeRecord e = Edge(from, to, T_from_to);
  e.method = "default";
  e.scores[kVerificationScoreKey] = verification;
  return e;
}

Eigen::Isometry3d Pose(double yaw, double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

storage::AtlasDb::AnchorPin Pin(const std::string& id, int64_t unix_ms) {
  return storage::AtlasDb::AnchorPin{id, unix_ms};
}

TEST(GraphModelTest, ComponentsAnchorsAndPoses) {
  const Eigen::Isometry3d T_a_b = Pose(0.5, 1, 2, 0);
  const Eigen::Isometry3d T_c_b = Pose(-0.3, 0, 4, 1);  // edge stored c -> b: walked backwards
  std::vector<storage::EdgeRecord> edges = {
      Edge("a", "b", T_a_b), Edge("c", "b", T_c_b),
      Edge("d", "a", Pose(0, 9, 9, 9), EdgeStatus::kRejected)};
  const GraphModel graph =
      BuildGraphModel({Submap("a"), Submap("b"), Submap("c"), Submap("d", "q")}, edges);

  ASSERT_EQ(graph.components.size(), 2u);
  EXPECT_EQ(graph.components[0].component_id, "a");
  EXPECT_EQ(graph.components[0].anchor_submap_id, "a");
  EXPECT_FALSE(graph.components[0].anchor_pinned);
  EXPECT_EQ(graph.components[0].submap_ids, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(graph.components[1].component_id, "d");  // the rejected edge does not join
  EXPECT_EQ(graph.Largest()->component_id, "a");
  EXPECT_EQ(graph.ComponentOf("c")->component_id, "a");
  EXPECT_EQ(graph.ComponentOf("zzz"), nullptr);

  EXPECT_EQ(graph.FindNode("c")->component_id, "a");
  EXPECT_EQ(graph.FindNode("a")->tree_edge, -1);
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

TEST(GraphModelTest, PosesFollowTheGoodEdgesAroundACycle) {
  // a -> b -> c validated; a -> c a given hint that is off by a metre. A breadth-first walk from
  // a would place c through the direct hint edge; the spanning tree goes through b.
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const Eigen::Isometry3d T_b_c = Pose(-0.1, 3, 1, 0);
  const Eigen::Isometry3d T_a_c_wrong = Pose(0.1, 8, 1, 0);
  const std::vector<storage::EdgeRecord> edges = {
      Edge("a", "c", T_a_c_wrong), Aligned("a", "b", T_a_b, 0.9), Aligned("b", "c", T_b_c, 0.8)};
  const GraphModel graph = BuildGraphModel({Submap("a"), Submap("b"), Submap("c")}, edges);
  ASSERT_EQ(graph.components.size(), 1u);
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(T_a_b * T_b_c, 1e-12));
  EXPECT_EQ(graph.FindNode("c")->tree_edge, 2);
  EXPECT_EQ(graph.FindNode("b")->tree_edge, 1);
  EXPECT_FALSE(graph.IsTreeEdge(0));  // the cycle closure is kept, off the tree
  EXPECT_EQ(graph.edges.size(), 3u);
  EXPECT_TRUE(graph.IsTreeEdge(1));
  EXPECT_TRUE(graph.IsTreeEdge(2));
}

TEST(GraphModelTest, AmongValidatedEdgesTheHigherVerificationWins) {
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const Eigen::Isometry3d T_b_c = Pose(-0.1, 3, 1, 0);
  const Eigen::Isometry3d T_a_c = Pose(0.1, 7.5, 1.2, 0);  // disagrees a little with a-b-c
  const std::vector<storage::EdgeRecord> edges = {
      Aligned("a", "b", T_a_b, 0.9), Aligned("b", "c", T_b_c, 0.3), Aligned("a", "c", T_a_c, 0.7)};
  const GraphModel graph = BuildGraphModel({Submap("a"), Submap("b"), Submap("c")}, edges);
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(T_a_c, 1e-12));
  EXPECT_FALSE(graph.IsTreeEdge(1));
}

// Verification scores run to 2 (both maps' overlap shares): above 1 they still rank.
TEST(GraphModelTest, VerificationScoresAboveOneStillRank) {
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const Eigen::Isometry3d T_b_c = Pose(-0.1, 3, 1, 0);
  const Eigen::Isometry3d T_a_c = Pose(0.1, 7.5, 1.2, 0);
  const std::vector<storage::EdgeRecord> edges = {
      Aligned("a", "b", T_a_b, 1.9), Aligned("b", "c", T_b_c, 1.2), Aligned("a", "c", T_a_c, 1.8)};
  const GraphModel graph = BuildGraphModel({Submap("a"), Submap("b"), Submap("c")}, edges);
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(T_a_c, 1e-12));
  EXPECT_FALSE(graph.IsTreeEdge(1));
}

TEST(GraphModelTest, PinnedAndManualEdgesBeatValidatedOnes) {
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const Eigen::Isometry3d T_b_c = Pose(-0.1, 3, 1, 0);
  const Eigen::Isometry3d T_a_c = Pose(0.0, 5, 5, 0);
  storage::EdgeRecord manual = Edge("a", "c", T_a_c);
  manual.method = kManualMethod;
  const GraphModel by_manual =
      BuildGraphModel({Submap("a"), Submap("b"), Submap("c")},
                      {Aligned("a", "b", T_a_b, 0.99), Aligned("b", "c", T_b_c, 0.99), manual});
  EXPECT_TRUE(by_manual.FindNode("c")->T_component_submap.isApprox(T_a_c, 1e-12));

  storage::EdgeRecord pinned_hint = Edge("a", "c", T_a_c);  // a given hint an admin pinned
  pinned_hint.pinned = true;
  const GraphModel by_pin = BuildGraphModel(
      {Submap("a"), Submap("b"), Submap("c")},
      {Aligned("a", "b", T_a_b, 0.99), Aligned("b", "c", T_b_c, 0.99), pinned_hint});
  EXPECT_TRUE(by_pin.FindNode("c")->T_component_submap.isApprox(T_a_c, 1e-12));
}

TEST(GraphModelTest, UnverifiedEdgesJoinButOnlyPlaceWhenNothingBetterDoes) {
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const Eigen::Isometry3d T_b_c = Pose(-0.1, 3, 1, 0);
  const Eigen::Isometry3d T_a_c = Pose(0.0, 5, 5, 0);
  const GraphModel graph = BuildGraphModel(
      {Submap("a"), Submap("b"), Submap("c"), Submap("d")},
      {Edge("a", "c", T_a_c, EdgeStatus::kUnverified), Edge("a", "b", T_a_b), Edge("b", "c", T_b_c),
       Edge("c", "d", Pose(0, 1, 0, 0), EdgeStatus::kUnverified)});
  ASSERT_EQ(graph.components.size(), 1u);  // d is joined by an unverified edge alone
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(T_a_b * T_b_c, 1e-12));
  EXPECT_TRUE(
      graph.FindNode("d")->T_component_submap.isApprox(T_a_b * T_b_c * Pose(0, 1, 0, 0), 1e-12));
}

TEST(GraphModelTest, RejectedAndSupersededEdgesAreIgnored) {
  const Eigen::Isometry3d T_a_b = Pose(0.2, 4, 0, 0);
  const GraphModel graph = BuildGraphModel(
      {Submap("a"), Submap("b"), Submap("c")},
      {Edge("a", "b", Pose(0, 50, 0, 0), EdgeStatus::kSuperseded), Aligned("a", "b", T_a_b, 0.1),
       Edge("b", "c", Pose(0, 1, 0, 0), EdgeStatus::kRejected)});
  ASSERT_EQ(graph.components.size(), 2u);
  EXPECT_TRUE(graph.FindNode("b")->T_component_submap.isApprox(T_a_b, 1e-12));
  EXPECT_EQ(graph.FindNode("c")->component_id, "c");
  EXPECT_TRUE(graph.FindNode("c")->T_component_submap.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_FALSE(graph.IsTreeEdge(0));
  EXPECT_FALSE(graph.IsTreeEdge(2));
}

// The poses of a set made before a refinement replaced the robot's edge would place b where the
// refinement says it is not: the component falls back to its spanning tree until a new set.
TEST(GraphModelTest, AStoredPoseSetOnlyAppliesToTheInputsItWasMadeFrom) {
  const storage::EdgeRecord hint = Edge("a", "b", Pose(0, 5, 0, 0));
  const GraphModel before = BuildGraphModel({Submap("a"), Submap("b")}, {hint});
  storage::PoseSet set;
  set.pose_version = 1;
  const Eigen::Isometry3d T_a_b_optimised = Pose(0, 5.1, 0, 0);
  for (const auto& [id, pose] :
       {std::pair{"a", Eigen::Isometry3d::Identity()}, std::pair{"b", T_a_b_optimised}}) {
    set.poses.push_back({id, 1, "a", pose.matrix(), before.components.front().inputs_fingerprint});
  }
  const GraphModel same = BuildGraphModel({Submap("a"), Submap("b")}, {hint}, {}, set);
  ASSERT_TRUE(same.components.front().poses_optimised);
  EXPECT_TRUE(same.FindNode("b")->T_component_submap.isApprox(T_a_b_optimised, 1e-12));

  storage::EdgeRecord superseded = hint;
  superseded.status = EdgeStatus::kSuperseded;
  const Eigen::Isometry3d T_a_b_refined = Pose(0.02, 4.8, 0, 0);
  const GraphModel after = BuildGraphModel(
      {Submap("a"), Submap("b")}, {superseded, Aligned("a", "b", T_a_b_refined, 0.5)}, {}, set);
  ASSERT_EQ(after.components.size(), 1u);
  EXPECT_FALSE(after.components.front().poses_optimised);
  EXPECT_NE(after.components.front().inputs_fingerprint,
            before.components.front().inputs_fingerprint);
  EXPECT_TRUE(after.FindNode("b")->T_component_submap.isApprox(T_a_b_refined, 1e-12));
}

TEST(GraphModelTest, APinnedAnchorGivesTheComponentItsFrame) {
  const Eigen::Isometry3d T_a_b = Pose(0.5, 1, 2, 0);
  const Eigen::Isometry3d T_b_c = Pose(0.1, 0, 3, 0);
  const std::vector<storage::SubmapRecord> submaps = {Submap("a"), Submap("b"), Submap("c"),
                                                      Submap("x")};
  const std::vector<storage::EdgeRecord> edges = {Edge("a", "b", T_a_b), Edge("b", "c", T_b_c)};

  const GraphModel pinned = BuildGraphModel(submaps, edges, {Pin("b", 10), Pin("ghost", 11)});
  ASSERT_EQ(pinned.components.size(), 2u);
  const GraphModel::ComponentInfo& component = pinned.components[0];
  EXPECT_EQ(component.anchor_submap_id, "b");
  EXPECT_EQ(component.component_id, "b");
  EXPECT_TRUE(component.anchor_pinned);
  EXPECT_EQ(component.submap_ids, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(pinned.FindNode("a")->component_id, "b");
  EXPECT_TRUE(pinned.FindNode("b")->T_component_submap.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(pinned.FindNode("a")->T_component_submap.isApprox(T_a_b.inverse(), 1e-12));
  EXPECT_TRUE(pinned.FindNode("c")->T_component_submap.isApprox(T_b_c, 1e-12));
  EXPECT_FALSE(pinned.components[1].anchor_pinned);  // x's own component is untouched

  // Two pins in one component (e.g. after a merge): the later one wins.
  const GraphModel repinned = BuildGraphModel(submaps, edges, {Pin("b", 10), Pin("c", 20)});
  EXPECT_EQ(repinned.components[0].anchor_submap_id, "c");
  EXPECT_TRUE(
      repinned.FindNode("a")->T_component_submap.isApprox((T_a_b * T_b_c).inverse(), 1e-12));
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
  EXPECT_FALSE(graph.IsTreeEdge(0));
}

TEST(EdgeQualityTest, TiersThenVerificationThenInformation) {
  storage::EdgeRecord unverified = Edge("a", "b", Pose(0, 0, 0, 0), EdgeStatus::kUnverified);
  storage::EdgeRecord given = Edge("a", "b", Pose(0, 0, 0, 0));
  storage::EdgeRecord odometry = given;
  odometry.method = "odometry";
  storage::EdgeRecord weak = Aligned("a", "b", Pose(0, 0, 0, 0), 0.4);
  storage::EdgeRecord strong = Aligned("a", "b", Pose(0, 0, 0, 0), 0.6);
  storage::EdgeRecord manual = given;
  manual.method = kManualMethod;
  EXPECT_EQ(QualityOf(unverified).tier, EdgeTier::kUnverified);
  EXPECT_EQ(QualityOf(given).tier, EdgeTier::kGiven);
  EXPECT_EQ(QualityOf(odometry).tier, EdgeTier::kGiven);
  EXPECT_EQ(QualityOf(weak).tier, EdgeTier::kValidated);
  EXPECT_EQ(QualityOf(manual).tier, EdgeTier::kAdmin);
  EXPECT_TRUE(QualityOf(unverified) < QualityOf(given));
  EXPECT_TRUE(QualityOf(given) < QualityOf(weak));
  EXPECT_TRUE(QualityOf(weak) < QualityOf(strong));
  EXPECT_TRUE(QualityOf(strong) < QualityOf(manual));
  EXPECT_FALSE(QualityOf(strong) < QualityOf(weak));

  // Same verification: the edge whose weakest translational direction is better known wins.
  storage::EdgeRecord sharp = strong;
  sharp.information.bottomRightCorner<3, 3>() = Eigen::Vector3d(400, 900, 100).asDiagonal();
  storage::EdgeRecord sliding = strong;
  sliding.information.bottomRightCorner<3, 3>() = Eigen::Vector3d(400, 900, 1).asDiagonal();
  EXPECT_DOUBLE_EQ(QualityOf(sharp).information, 100.0);
  EXPECT_TRUE(QualityOf(sliding) < QualityOf(sharp));
  // Scores outside [0, kMaxVerificationScore] or not finite do not outrank a real score.
  storage::EdgeRecord bogus = strong;
  bogus.scores[kVerificationScoreKey] = std::nan("");
  EXPECT_DOUBLE_EQ(QualityOf(bogus).verification, 0.0);
  bogus.scores[kVerificationScoreKey] = 7.0;
  EXPECT_DOUBLE_EQ(QualityOf(bogus).verification, kMaxVerificationScore);
}

TEST(DotWriterTest, ClustersStatusesRobotsAndAnchors) {
  storage::EdgeRecord rejected =
      Edge("c", "a", Eigen::Isometry3d::Identity(), EdgeStatus::kRejected);
  rejected.method = "yaw\"search";
  rejected.scores["fitness"] = 0.25;
  storage::EdgeRecord aligned = Aligned("a", "b", Eigen::Isometry3d::Identity(), 0.875);
  aligned.scores["overlap"] = 0.5;
  aligned.pinned = true;
  storage::EdgeRecord unverified =
      Edge("b", "d", Eigen::Isometry3d::Identity(), EdgeStatus::kUnverified);
  const GraphModel graph =
      BuildGraphModel({Submap("a"), Submap("b", "r2"), Submap("c"), Submap("d", "r2")},
                      {aligned, rejected, unverified}, {Pin("b", 5)});
  const std::string dot = WriteDot(graph);
  EXPECT_EQ(dot.rfind("digraph atlas {", 0), 0u);
  EXPECT_NE(dot.find("subgraph cluster_0"), std::string::npos);
  EXPECT_NE(dot.find("subgraph cluster_1"), std::string::npos);
  EXPECT_EQ(dot.find("subgraph cluster_2"), std::string::npos);
  EXPECT_NE(dot.find("subgraph cluster_legend"), std::string::npos);
  // Edges: id, method, status, pin and scores in the label; status in the style.
  const std::string aligned_label = "#" + std::to_string(aligned.edge_id) +
                                    " default, pinned\\nverification_score 0.875\\noverlap 0.5";
  EXPECT_NE(dot.find("s0 -> s1 [label=\"" + aligned_label + "\", style=bold]"), std::string::npos)
      << dot;
  EXPECT_NE(dot.find("yaw\\\"search, rejected\\nfitness=0.25\", style=dashed, color=grey"),
            std::string::npos)
      << dot;  // quote escaped
  EXPECT_NE(dot.find("relative, unverified\", style=dashed, color=darkorange"), std::string::npos)
      << dot;
  // Robots: one fill colour each, with a legend.
  EXPECT_NE(dot.find("label=\"a\\nrobot r, v1\", fillcolor=\"#8dd3c7\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("label=\"d\\nrobot r2, v1\", fillcolor=\"#ffffb3\""), std::string::npos)
      << dot;
  EXPECT_NE(dot.find("[label=\"robot r2\", fillcolor=\"#ffffb3\"]"), std::string::npos) << dot;
  // The pinned anchor b is bold and says so.
  EXPECT_NE(dot.find("label=\"b\\nrobot r2, v1\\nanchor (pinned)\", fillcolor=\"#ffffb3\", "
                     "penwidth=3"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("label=\"component b\""), std::string::npos) << dot;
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
