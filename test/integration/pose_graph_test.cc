// Pose-graph optimisation on an atlas made from one real map: fr_078_tidyup cut into 4 x 3
// overlapping tiles, each moved into a frame of its own by a seeded random pose and stored with
// its octree as a submap in a real atlas database file. Every two overlapping tiles get an edge
// with the true relative pose and a known small error; tile-5 -> tile-6 gets a deliberately
// wrong one that the spanning tree trusts (pose_graph_scenario.h). After the optimisation the
// poses must be closer to the truth than the spanning tree's, and the wrong edge must be suspect.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "atlas/server/atlas_view.h"
#include "atlas/server/conversions.h"
#include "atlas/server/dot_writer.h"
#include "atlas/server/pose_graph_optimizer.h"
#include "atlas/storage/atlas_db.h"
#include "e2e_scenario.h"
#include "pose_graph_scenario.h"

namespace atlas::integration {
namespace {

constexpr uint64_t kPoseSeed = 20261215;

class PoseGraphTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto tidyup = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
    ASSERT_NE(tidyup, nullptr);
    const std::vector<bench::SubmapCut> tiles = tidyup->Tiles(4, 3, kPoseSeed);
    scenario_ = FromTiles(tiles, {{"tile-5", "tile-6"}}, EdgeNoise());
    ASSERT_EQ(scenario_.wrong_edge_ids.size(), 1u);
    path_ = ::testing::TempDir() + "/pose_graph_" + std::to_string(getpid()) + ".db";
    std::remove(path_.c_str());
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{path_});
    ASSERT_TRUE(db.ok()) << db.status();
    db_ = std::move(*db);
    for (size_t i = 0; i < tiles.size(); ++i) {
      auto stored = db_->InsertSubmapVersion(scenario_.submaps[i], tiles[i].EncodeBinary(), false);
      ASSERT_TRUE(stored.ok()) << stored.status();
    }
    for (const storage::EdgeRecord& edge : scenario_.edges) {
      auto stored = db_->InsertEdge(edge);
      ASSERT_TRUE(stored.ok()) << stored.status();
      ASSERT_EQ(stored->edge_id, edge.edge_id);  // a fresh database numbers them as inserted
    }
  }
  void TearDown() override {
    db_.reset();
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
  }

  int64_t wrong_edge_id() const { return scenario_.wrong_edge_ids.front(); }
  int edge_count() const { return static_cast<int>(scenario_.edges.size()); }

  std::shared_ptr<const server::GraphModel> Model() {
    EXPECT_TRUE(view_.Refresh(*db_).ok());
    return view_.Snapshot();
  }

  server::ComponentPoses Optimise(const server::GraphModel& model) {
    EXPECT_EQ(model.components.size(), 1u);
    auto poses = server::OptimiseComponent(model, model.components.front(), params_);
    EXPECT_TRUE(poses.ok()) << poses.status();
    return poses.ok() ? *poses : server::ComponentPoses{};
  }

  void StorePoses(const server::ComponentPoses& poses) {
    storage::PoseSet set;
    set.poses = poses.poses;
    set.suspects = poses.suspects;
    ASSERT_TRUE(db_->StorePoseSet(set).ok());
  }

  static void Print(const char* when, const PoseErrors& e) {
    std::cout << "[ errors   ] " << when << ": max " << e.max_rotation_deg << " deg, max "
              << e.max_translation_m << " m, rms " << e.rms_translation_m << " m\n";
  }

  PoseGraphScenario scenario_;
  std::string path_;
  std::unique_ptr<storage::AtlasDb> db_;
  server::AtlasView view_;
  server::PoseGraphParams params_;
};

TEST_F(PoseGraphTest, OptimisedPosesBeatTheSpanningTreeAndTheWrongEdgeIsSuspect) {
  const std::shared_ptr<const server::GraphModel> tree = Model();
  ASSERT_EQ(tree->components.size(), 1u);
  EXPECT_FALSE(tree->components.front().poses_optimised);
  const PoseErrors before = ErrorsAgainstTruth(*tree, scenario_);

  const server::ComponentPoses poses = Optimise(*tree);
  ASSERT_EQ(poses.suspects.size(), 1u);
  EXPECT_EQ(poses.suspects.front().edge_id, wrong_edge_id());
  EXPECT_GT(poses.suspects.front().rotation_deg, params_.suspect_rotation_deg);
  EXPECT_EQ(poses.edges_used, edge_count() - 1);
  EXPECT_LT(poses.final_rms, poses.initial_rms);
  StorePoses(poses);

  const std::shared_ptr<const server::GraphModel> optimised = Model();
  EXPECT_EQ(optimised->pose_version, 1);
  ASSERT_TRUE(optimised->components.front().poses_optimised);
  for (const auto& node : optimised->nodes) {
    EXPECT_TRUE(node.pose_optimised) << node.submap.submap_id;
  }
  ASSERT_NE(optimised->SuspectOf(wrong_edge_id()), nullptr);
  const PoseErrors after = ErrorsAgainstTruth(*optimised, scenario_);
  std::cout << "[ graph    ] " << scenario_.submaps.size() << " tiles, " << edge_count()
            << " edges, " << poses.solves << " solves, " << poses.seconds << " s\n";
  Print("spanning tree", before);
  Print("optimised", after);
  EXPECT_LT(after.max_translation_m, before.max_translation_m);
  EXPECT_LT(after.max_rotation_deg, before.max_rotation_deg);
  EXPECT_LT(after.rms_translation_m, before.rms_translation_m);

  // The graph's outputs say so: GetGraph's edge status and the rendering.
  for (const storage::EdgeRecord& edge : optimised->edges) {
    const v1::GraphEdge proto = server::EdgeToProto(edge, optimised->SuspectOf(edge.edge_id));
    EXPECT_EQ(proto.status() == v1::EDGE_STATUS_SUSPECT, edge.edge_id == wrong_edge_id());
  }
  EXPECT_NE(server::WriteDot(*optimised).find("suspect"), std::string::npos);
}

TEST_F(PoseGraphTest, AConfirmedEdgeIsNeverSuspectAndARejectedOneIsGone) {
  ASSERT_TRUE(db_->SetEdgePinned(wrong_edge_id(), true).ok());  // what `edge confirm` does
  const server::ComponentPoses confirmed = Optimise(*Model());
  EXPECT_TRUE(confirmed.suspects.empty());
  EXPECT_EQ(confirmed.edges_used, edge_count());

  ASSERT_TRUE(db_->SetEdgeStatus(wrong_edge_id(), storage::EdgeStatus::kRejected).ok());
  const std::shared_ptr<const server::GraphModel> tree = Model();
  const PoseErrors tree_errors = ErrorsAgainstTruth(*tree, scenario_);
  const server::ComponentPoses rejected = Optimise(*tree);
  EXPECT_TRUE(rejected.suspects.empty());
  EXPECT_EQ(rejected.edges_used, edge_count() - 1);
  StorePoses(rejected);
  const PoseErrors after = ErrorsAgainstTruth(*Model(), scenario_);
  Print("spanning tree without the rejected edge", tree_errors);
  Print("optimised without the rejected edge", after);
  EXPECT_LT(after.rms_translation_m, tree_errors.rms_translation_m);  // the cycles average
  EXPECT_LT(after.max_rotation_deg, 1.0);
}

}  // namespace
}  // namespace atlas::integration
