// The pose-graph optimisation on small synthetic graphs (the real-map case is in
// test/integration/pose_graph_test.cc), and GraphOptimizer's scheduling over a real database.
#include "atlas/server/pose_graph_optimizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <thread>

#include "atlas/server/atlas_view.h"
#include "atlas/server/edge_information.h"
#include "atlas/server/graph_optimizer.h"
#include "atlas/server/worker_pool.h"
#include "spdlog/sinks/null_sink.h"
#include "spdlog/spdlog.h"

namespace atlas::server {
namespace {

storage::SubmapRecord Submap(const std::string& id) {
  storage::SubmapRecord s;
  s.submap_id = id;
  s.robot_id = "r";
  s.version = 1;
  s.resolution = 0.05;
  s.bounding_box.min = Eigen::Vector3d(-1, -1, 0);
  s.bounding_box.max = Eigen::Vector3d(3, 1, 2);
  return s;
}

Eigen::Isometry3d Pose(double yaw_deg, double x, double y) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, 0));
  t.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  return t;
}

storage::EdgeRecord Edge(int64_t id, const std::string& from, const std::string& to,
                         const Eigen::Isometry3d& T_from_to) {
  storage::EdgeRecord e;
  e.edge_id = id;
  e.from_submap_id = from;
  e.to_submap_id = to;
  e.T_from_to = T_from_to.matrix();
  e.method = "default";
  e.information = HeuristicInformation("default");
  return e;
}

// a -> b -> c -> d -> a around a square, each edge 2 m ahead and a quarter turn.
std::vector<storage::EdgeRecord> Square() {
  const Eigen::Isometry3d step = Pose(90, 2, 0);
  return {Edge(1, "a", "b", step), Edge(2, "b", "c", step), Edge(3, "c", "d", step),
          Edge(4, "d", "a", step)};
}

GraphModel Model(std::vector<storage::EdgeRecord> edges) {
  return BuildGraphModel({Submap("a"), Submap("b"), Submap("c"), Submap("d")}, std::move(edges));
}

double Distance(const Eigen::Matrix4d& a, const alignment::Transform& b) {
  return (a - b.matrix()).norm();
}

TEST(PoseGraphOptimizerTest, AConsistentCycleKeepsItsPosesAndHasNoSuspect) {
  const GraphModel model = Model(Square());
  auto poses = OptimiseComponent(model, model.components.front(), PoseGraphParams());
  ASSERT_TRUE(poses.ok()) << poses.status();
  EXPECT_TRUE(poses->suspects.empty());
  EXPECT_EQ(poses->edges_used, 4);
  ASSERT_EQ(poses->poses.size(), 4u);
  for (const storage::OptimisedPose& pose : poses->poses) {
    EXPECT_EQ(pose.component_id, "a");
    EXPECT_LT(Distance(pose.T_component_submap, model.FindNode(pose.submap_id)->T_component_submap),
              1e-6)
        << pose.submap_id;
  }
  EXPECT_LT(poses->final_rms, 1e-6);
}

TEST(PoseGraphOptimizerTest, SmallDisagreementsAreSharedAroundTheCycle) {
  std::vector<storage::EdgeRecord> edges = Square();
  edges[3].T_from_to = (Pose(90, 2, 0) * Pose(0.6, 0.08, 0)).matrix();  // off by 0.6 deg, 8 cm
  const GraphModel model = Model(edges);
  auto poses = OptimiseComponent(model, model.components.front(), PoseGraphParams());
  ASSERT_TRUE(poses.ok());
  EXPECT_TRUE(poses->suspects.empty());
  EXPECT_LT(poses->final_rms, poses->initial_rms);
}

TEST(PoseGraphOptimizerTest, TheEdgeTheCyclesDisagreeWithIsSuspect) {
  std::vector<storage::EdgeRecord> edges = Square();
  edges.push_back(Edge(5, "a", "c", Pose(180, 2, 2)));                 // the diagonal, consistent
  edges.push_back(Edge(6, "b", "d", Pose(180, 2, 2)));                 // consistent too
  edges[1].T_from_to = (Pose(90, 2, 0) * Pose(8, 0.7, 0.3)).matrix();  // b -> c is wrong
  const GraphModel model = Model(edges);
  auto poses = OptimiseComponent(model, model.components.front(), PoseGraphParams());
  ASSERT_TRUE(poses.ok());
  ASSERT_EQ(poses->suspects.size(), 1u);
  EXPECT_EQ(poses->suspects.front().edge_id, 2);
  EXPECT_GT(poses->suspects.front().rotation_deg, 5.0);
}

TEST(PoseGraphOptimizerTest, PinnedEdgesAndBridgesAreNeverSuspect) {
  std::vector<storage::EdgeRecord> edges = Square();
  edges[1].T_from_to = (Pose(90, 2, 0) * Pose(8, 0.7, 0.3)).matrix();
  edges[1].pinned = true;                            // an admin confirmed it
  edges[3].status = storage::EdgeStatus::kRejected;  // the chain a-b-c-d: every edge a bridge
  const GraphModel model = Model(edges);
  auto poses = OptimiseComponent(model, model.components.front(), PoseGraphParams());
  ASSERT_TRUE(poses.ok());
  EXPECT_TRUE(poses->suspects.empty());
  EXPECT_EQ(poses->edges_used, 3);
}

TEST(PoseGraphOptimizerTest, StopEndsTheSolve) {
  std::vector<storage::EdgeRecord> edges = Square();
  edges[1].T_from_to = (Pose(90, 2, 0) * Pose(3, 0.2, 0)).matrix();
  const GraphModel model = Model(edges);
  auto poses =
      OptimiseComponent(model, model.components.front(), PoseGraphParams(), [] { return true; });
  EXPECT_TRUE(absl::IsCancelled(poses.status())) << poses.status();
}

TEST(PoseGraphOptimizerTest, ASingleSubmapIsItsOwnAnchor) {
  const GraphModel model = BuildGraphModel({Submap("solo")}, {});
  auto poses = OptimiseComponent(model, model.components.front(), PoseGraphParams());
  ASSERT_TRUE(poses.ok());
  ASSERT_EQ(poses->poses.size(), 1u);
  EXPECT_TRUE(poses->poses.front().T_component_submap.isIdentity());
  EXPECT_EQ(poses->solves, 0);
}

TEST(EdgeInformationTest, HeuristicsAndConditioning) {
  storage::EdgeRecord odometry = Edge(1, "a", "b", Pose(0, 1, 0));
  odometry.method = "odometry";
  odometry.information.setZero();
  EXPECT_NEAR(InformationOf(odometry)(3, 3), 1 / (0.2 * 0.2), 1e-9);
  // An ICP estimate far too confident is held at the floor (1 cm, 0.1 deg) ...
  storage::EdgeRecord icp = Edge(2, "a", "b", Pose(0, 1, 0));
  icp.information = storage::Information6d::Identity() * 1e12;
  const storage::Information6d floored = ConditionedInformation(icp, 0.1 * M_PI / 180, 0.01);
  EXPECT_NEAR(floored(3, 3), 1e4, 1e-3);
  // ... and an unverified edge counts a ninth.
  icp.status = storage::EdgeStatus::kUnverified;
  EXPECT_NEAR(ConditionedInformation(icp, 0.1 * M_PI / 180, 0.01)(3, 3), 1e4 / 9, 1e-3);
}

// GraphOptimizer over a real database, view and pool, as the coordinator wires them.
class GraphOptimizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{":memory:"});
    ASSERT_TRUE(db.ok());
    db_ = std::make_unique<LockedDb>(std::move(*db));
    optimizer_ = std::make_unique<GraphOptimizer>(
        PoseGraphParams(), *db_, view_, pool_,
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>()));
    view_.SetChangeListener([this] { optimizer_->Request(); });
  }
  void TearDown() override {
    optimizer_->Stop();
    pool_.Join();
  }
  void Write(const std::function<absl::Status(storage::AtlasDb&)>& write) {
    ASSERT_TRUE(db_->With([&](storage::AtlasDb& db) {
                     if (absl::Status s = write(db); !s.ok()) return s;
                     return view_.Refresh(db);
                   })
                    .ok());
  }
  // Waits (bounded) for the optimizer to be idle with at least `runs` runs stored.
  GraphOptimizer::Stats WaitForRuns(uint64_t runs) {
    for (int i = 0; i < 500 && optimizer_->stats().runs < runs; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(pool_.WaitIdle(std::chrono::seconds(10)));
    return optimizer_->stats();
  }

  std::unique_ptr<LockedDb> db_;
  AtlasView view_;
  WorkerPool pool_{WorkerPool::Params{1, 16}};
  std::unique_ptr<GraphOptimizer> optimizer_;
};

TEST_F(GraphOptimizerTest, EveryGraphChangeIsOptimisedAndPublished) {
  Write([](storage::AtlasDb& db) {
    for (const char* id : {"a", "b", "c", "d"}) {
      storage::SubmapRecord s = Submap(id);
      s.version = 0;
      if (auto stored = db.InsertSubmapVersion(s, "x", false); !stored.ok()) return stored.status();
    }
    for (storage::EdgeRecord edge : Square()) {
      edge.edge_id = 0;
      if (auto stored = db.InsertEdge(edge); !stored.ok()) return stored.status();
    }
    return absl::OkStatus();
  });
  const GraphOptimizer::Stats first = WaitForRuns(1);
  EXPECT_EQ(first.runs, 1u);
  EXPECT_EQ(first.pose_version, 1);
  std::shared_ptr<const GraphModel> model = view_.Snapshot();
  EXPECT_EQ(model->pose_version, 1);
  ASSERT_EQ(model->components.size(), 1u);
  EXPECT_TRUE(model->components.front().poses_optimised);

  // A request without a change stores nothing new.
  optimizer_->Request();
  EXPECT_EQ(WaitForRuns(1).pose_version, 1);

  // Rejecting an edge changes the component: a new version.
  Write([](storage::AtlasDb& db) { return db.SetEdgeStatus(1, storage::EdgeStatus::kRejected); });
  EXPECT_EQ(WaitForRuns(2).pose_version, 2);
  EXPECT_EQ(view_.Snapshot()->pose_version, 2);
  EXPECT_TRUE(view_.Snapshot()->components.front().poses_optimised);
}

TEST_F(GraphOptimizerTest, NothingRunsAfterStop) {
  optimizer_->Stop();
  Write([](storage::AtlasDb& db) {
    storage::SubmapRecord s = Submap("a");
    s.version = 0;
    return db.InsertSubmapVersion(s, "x", false).status();
  });
  EXPECT_TRUE(pool_.WaitIdle(std::chrono::seconds(10)));
  EXPECT_EQ(optimizer_->stats().runs, 0u);
  EXPECT_EQ(view_.Snapshot()->pose_version, 0);
}

}  // namespace
}  // namespace atlas::server
