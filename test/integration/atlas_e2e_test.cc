// The server's main job, end to end through a real atlasd on 127.0.0.1: robots that never met
// upload submaps cut from one real map (fr_078_tidyup, 5 cm), each moved into a frame of its own
// by a seeded random rigid pose (any yaw, a tilt of a few degrees, metres of shift) and uploaded
// with its pose unknown. The server must align them into one component whose poses agree with
// the truth and whose merged region agrees with the original map; a robot's new version and its
// odometry-posed next submap must take the refinement path; a submap of another building must
// stay on its own; and uploads at once must end where the same uploads one by one end. Each runs
// on SQLite and on PostgreSQL.
#include <gtest/gtest.h>
#include <signal.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "atlas_backend.h"
#include "atlas_session.h"
#include "atlasd_process.h"
#include "bench_octree_io.h"
#include "e2e_scenario.h"
#include "map_agreement.h"
#include "submap_cuts.h"

namespace atlas::integration {
namespace {

using alignment::Box;
using alignment::Transform;
using bench::SubmapCut;

constexpr double kRotationToleranceDeg = 1.0;
// Poses optimised over every edge, cycles included: measured worst 0.72 deg, 1.7 voxels (the
// spanning tree alone placed a tile three edges from the anchor 2.5 voxels off).
constexpr double kTranslationToleranceVoxels = 2.0;
constexpr uint64_t kPoseSeed = 20261214;

// A part of building 079 of about one tile's size: 5 cm too, so the server really compares it.
const Box kOtherBuildingBox =
    Box::FromCorners(Eigen::Vector3d(0.0, -9.0, -0.5), Eigen::Vector3d(6.0, 0.0, 3.0));

class AtlasE2eTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("atlas_e2e");
    ASSERT_FALSE(dir_.empty());
    scenario_ = TidyupScenario::Load(ATLAS_TEST_DATA_DIR, kPoseSeed);
    ASSERT_NE(scenario_, nullptr) << "cannot read fr_078_tidyup.bt";
    area_ = TidyupArea();
    resolution_ = scenario_->map().getResolution();
  }

  void TearDown() override {
    sessions_.clear();
    for (auto& [name, process] : processes_) {
      if (process.pid > 0) StopAtlasd(process, SIGKILL, std::chrono::seconds(10));
    }
    RemoveUnlessFailed(dir_);
  }

  // A real atlasd on a fresh atlas of its own; its session (gRPC client and job log).
  AtlasSession& Start(const std::string& name) {
    absl::StatusOr<std::string> db = FreshAtlas(backend_, dir_, name);
    EXPECT_TRUE(db.ok()) << db.status();
    AtlasdProcess& process = processes_[name];
    process = SpawnAtlasd(ATLASD_PATH, NodeFlags(backend_, db.ok() ? *db : std::string(), 2),
                          dir_ + "/" + name, kStartWait);
    EXPECT_FALSE(process.address.empty()) << ReadWholeFile(process.stderr_path);
    auto& session = sessions_[name];
    session = std::make_unique<AtlasSession>(process.address);
    return *session;
  }

  // The scenarios, each run on SQLite and on PostgreSQL (defined below).
  void UnknownPosesJoinThenRefinementKeepsThem();
  void SubmapOfAnotherBuildingStaysUnlinked();
  void ConcurrentUploadsEndLikeOneByOne();

  double TranslationTolerance() const { return kTranslationToleranceVoxels * resolution_; }

  // Uploads the cut and waits for its job; the ended job.
  v1::Job UploadAndWait(AtlasSession& session, const std::string& robot, const SubmapCut& cut,
                        const v1::PoseHint& hint) {
    auto job = session.Upload(robot, cut, hint);
    EXPECT_TRUE(job.ok()) << cut.id << ": " << job.status();
    if (!job.ok()) return v1::Job();
    auto ended = session.jobs().WaitForEnd({*job}, kJobWait);
    EXPECT_TRUE(ended.ok()) << ended.status();
    return ended.ok() ? ended->front() : v1::Job();
  }

  // Each submap's pose relative to `reference`, estimated against the truth, measured at the
  // submap's centroid (where its voxels are).
  void ExpectPlacedLikeTruth(const std::map<std::string, PlacedSubmap>& placed,
                             const std::vector<const SubmapCut*>& cuts,
                             const SubmapCut& reference) {
    ASSERT_EQ(placed.count(reference.id), 1u) << reference.id;
    const PlacedSubmap& ref = placed.at(reference.id);
    for (const SubmapCut* cut : cuts) {
      ASSERT_EQ(placed.count(cut->id), 1u) << cut->id;
      const PlacedSubmap& at = placed.at(cut->id);
      ASSERT_EQ(at.component_id, ref.component_id) << cut->id;
      const Transform estimate = ref.T_component_submap.inverse() * at.T_component_submap;
      const Transform truth = reference.T_map_submap.inverse() * cut->T_map_submap;
      const bench::PlacementError error =
          bench::PlacementErrorAt(estimate, truth, cut->centroid_submap);
      std::cout << "[ pose     ] " << cut->id << " vs " << reference.id << ": "
                << error.rotation_deg << " deg, " << error.translation_m << " m\n";
      EXPECT_LE(error.rotation_deg, kRotationToleranceDeg) << cut->id;
      EXPECT_LE(error.translation_m, TranslationTolerance()) << cut->id;
    }
  }

  // The merged region over the whole area, in the anchor's frame, against the original map.
  void ExpectRegionLikeOriginal(AtlasSession& session, const SubmapCut& anchor, size_t submaps) {
    const Transform T_anchor_map = anchor.T_map_submap.inverse();
    auto region = session.QueryRegion(alignment::TransformBox(T_anchor_map, area_), anchor.id);
    ASSERT_TRUE(region.ok()) << region.status();
    EXPECT_EQ(region->info.component_id(), anchor.id);
    EXPECT_EQ(static_cast<size_t>(region->info.submap_ids_size()), submaps);
    // The cuts' edges are resampled twice (cut, then placed): compare inside a 2-voxel margin.
    Box inner = area_;
    inner.min.array() += 2 * resolution_;
    inner.max.array() -= 2 * resolution_;
    const bench::MapAgreement agreement =
        bench::CompareMaps(scenario_->map(), *region->tree, T_anchor_map,
                           [&](const Eigen::Vector3d& p) { return inner.Contains(p); });
    std::cout << "[ region   ] " << agreement.recalled << " of " << agreement.original_occupied
              << " occupied voxels recalled (" << agreement.Recall() << "); " << agreement.on_free
              << " of " << agreement.merged_occupied << " merged occupied voxels on free space ("
              << agreement.OnFreeShare() << ")\n";
    EXPECT_GT(agreement.original_occupied, 50000u);
    EXPECT_GE(agreement.Recall(), kMinRecall);
    EXPECT_LE(agreement.OnFreeShare(), kMaxOnFreeShare);
  }

  // Measured with the server aligning (six tiles, poses from the maximum spanning tree): recall
  // 0.995, 2.8 % on free space; a cut misplaced by 0.4 m scores about 0.5 and 30 %
  // (submap_cuts_test).
  static constexpr double kMinRecall = 0.95;
  static constexpr double kMaxOnFreeShare = 0.04;

  Backend backend_ = Backend::kSqlite;
  std::string dir_;
  std::unique_ptr<TidyupScenario> scenario_;
  Box area_;
  double resolution_ = 0.0;
  std::map<std::string, AtlasdProcess> processes_;
  std::map<std::string, std::unique_ptr<AtlasSession>> sessions_;
};

bool HasStageStartingWith(const std::vector<std::string>& stages, const std::string& prefix) {
  return std::any_of(stages.begin(), stages.end(),
                     [&](const std::string& s) { return s.rfind(prefix, 0) == 0; });
}

std::string Joined(const std::vector<std::string>& stages) {
  std::string out;
  for (const std::string& s : stages) out += (out.empty() ? "" : " | ") + s;
  return out;
}

std::vector<const SubmapCut*> Pointers(const std::vector<SubmapCut>& cuts) {
  std::vector<const SubmapCut*> out;
  for (const SubmapCut& cut : cuts) out.push_back(&cut);
  return out;
}

// Six tiles of unknown pose join one component placed like the truth; a new version and an
// odometry-posed next submap then take the refinement path and keep the poses.
void AtlasE2eTest::UnknownPosesJoinThenRefinementKeepsThem() {
  const std::vector<SubmapCut> tiles = scenario_->Six();
  AtlasSession& session = Start("atlas");
  for (size_t i = 0; i < tiles.size(); ++i) {
    const v1::Job job =
        UploadAndWait(session, TidyupScenario::RobotOf(i), tiles[i], UnknownPoseHint());
    EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << tiles[i].id << ": " << job.reason();
    std::cout << "[ job      ] " << tiles[i].id << ": "
              << Joined(session.jobs().Stages(job.job_id())) << " -> " << job.reason() << "\n";
  }
  auto graph = session.Graph();
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_EQ(graph->components_size(), 1) << graph->DebugString();
  const SubmapCut& anchor = tiles.front();  // the oldest submap anchors its component
  EXPECT_EQ(graph->components(0).anchor_submap_id(), anchor.id);
  auto placed = session.Placements();
  ASSERT_TRUE(placed.ok()) << placed.status();
  ExpectPlacedLikeTruth(*placed, Pointers(tiles), anchor);
  ExpectRegionLikeOriginal(session, anchor, tiles.size());

  // The last robot mapped on: a new version of its last submap, then a further one, both with
  // their odometry poses.
  const std::string robot = TidyupScenario::RobotOf(tiles.size() - 1);
  const SubmapCut version2 = scenario_->NewVersionOfLast();
  const SubmapCut further = scenario_->Further();
  // The new version re-validates its old edges from their transforms; the further submap
  // refines the pose its odometry gives after the new version. Neither needs the full search.
  const std::pair<const SubmapCut*, std::string> refinements[] = {
      {&version2, "revalidate "}, {&further, "refine given pose against " + version2.id}};
  for (const auto& [cut, path] : refinements) {
    const v1::Job job = UploadAndWait(
        session, robot, *cut, OdometryPoseHint(scenario_->T_odom_map() * cut->T_map_submap));
    EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << cut->id << ": " << job.reason();
    EXPECT_EQ(job.version(), cut == &version2 ? 2u : 1u) << cut->id;
    const std::vector<std::string> stages = session.jobs().Stages(job.job_id());
    std::cout << "[ job      ] " << cut->id << " v" << job.version() << ": " << Joined(stages)
              << " -> " << job.reason() << "\n";
    EXPECT_TRUE(HasStageStartingWith(stages, path)) << cut->id << ": " << Joined(stages);
    EXPECT_FALSE(HasStageStartingWith(stages, "full search")) << cut->id << ": " << Joined(stages);
  }

  graph = session.Graph();
  ASSERT_TRUE(graph.ok()) << graph.status();
  EXPECT_EQ(graph->components_size(), 1);
  placed = session.Placements();
  ASSERT_TRUE(placed.ok()) << placed.status();
  std::vector<const SubmapCut*> now = Pointers(tiles);
  now.back() = &version2;
  now.push_back(&further);
  ExpectPlacedLikeTruth(*placed, now, anchor);
}

TEST_F(AtlasE2eTest, UnknownPosesJoinOneComponentThenRefinementKeepsThem) {
  UnknownPosesJoinThenRefinementKeepsThem();
}

void AtlasE2eTest::SubmapOfAnotherBuildingStaysUnlinked() {
  const std::vector<SubmapCut> tiles = scenario_->Tiles(2, 1, kPoseSeed + 2);
  auto other_map = bench::ReadOctreeFile(std::string(ATLAS_TEST_DATA_DIR) + "/fr_079.bt");
  ASSERT_TRUE(other_map.ok()) << other_map.status();
  bench::Rng rng(kPoseSeed + 3);
  const SubmapCut other = bench::CutSubmap(**other_map, kOtherBuildingBox, "building-079",
                                           bench::RandomRigidPose(bench::RandomPoseParams(), rng));
  AtlasSession& session = Start("atlas");
  for (size_t i = 0; i < tiles.size(); ++i) {
    const v1::Job job =
        UploadAndWait(session, "robot-" + std::to_string(i), tiles[i], UnknownPoseHint());
    EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.reason();
  }
  const v1::Job job = UploadAndWait(session, "visitor", other, UnknownPoseHint());
  EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.reason();
  const std::vector<std::string> stages = session.jobs().Stages(job.job_id());
  std::cout << "[ job      ] " << other.id << ": " << Joined(stages) << " -> " << job.reason()
            << "\n";
  // It was compared with the atlas, not skipped.
  EXPECT_TRUE(HasStageStartingWith(stages, "align 1/")) << Joined(stages);

  auto graph = session.Graph();
  ASSERT_TRUE(graph.ok()) << graph.status();
  EXPECT_EQ(graph->components_size(), 2) << graph->DebugString();
  for (const v1::GraphEdge& edge : graph->edges()) {
    const bool touches = edge.from_submap_id() == other.id || edge.to_submap_id() == other.id;
    EXPECT_FALSE(touches && edge.status() == v1::EDGE_STATUS_ACCEPTED) << edge.DebugString();
  }
  auto placed = session.Placements();
  ASSERT_TRUE(placed.ok()) << placed.status();
  ASSERT_EQ(placed->count(other.id), 1u);
  EXPECT_EQ(placed->at(other.id).component_id, other.id);
  ExpectPlacedLikeTruth(*placed, Pointers(tiles), tiles.front());
}

void AtlasE2eTest::ConcurrentUploadsEndLikeOneByOne() {
  const std::vector<SubmapCut> tiles = scenario_->Tiles(2, 2, kPoseSeed + 4);
  AtlasSession& one_by_one = Start("one_by_one");
  for (size_t i = 0; i < tiles.size(); ++i) {
    const v1::Job job =
        UploadAndWait(one_by_one, "robot-" + std::to_string(i), tiles[i], UnknownPoseHint());
    EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.reason();
  }

  AtlasSession& together = Start("together");
  const std::string address = processes_["together"].address;
  std::vector<absl::StatusOr<uint64_t>> jobs(tiles.size(), absl::UnknownError("not uploaded"));
  std::vector<std::thread> robots;
  for (size_t i = 0; i < tiles.size(); ++i) {
    robots.emplace_back([&, i] {
      AtlasSession robot(address);  // each robot its own connection
      jobs[i] = robot.Upload("robot-" + std::to_string(i), tiles[i], UnknownPoseHint());
    });
  }
  for (std::thread& robot : robots) robot.join();
  std::vector<uint64_t> job_ids;
  for (const auto& job : jobs) {
    ASSERT_TRUE(job.ok()) << job.status();
    job_ids.push_back(*job);
  }
  auto ended = together.jobs().WaitForEnd(job_ids, kJobWait * static_cast<int>(tiles.size()));
  ASSERT_TRUE(ended.ok()) << ended.status();
  for (const v1::Job& job : *ended) EXPECT_EQ(job.state(), v1::JOB_STATE_DONE) << job.reason();

  auto placed_one = one_by_one.Placements();
  auto placed_together = together.Placements();
  ASSERT_TRUE(placed_one.ok() && placed_together.ok());
  // The same components (anchors may differ: "oldest" depends on arrival order).
  std::map<std::string, std::set<std::string>> members_one, members_together;
  for (const auto& [id, at] : *placed_one) members_one[at.component_id].insert(id);
  for (const auto& [id, at] : *placed_together) members_together[at.component_id].insert(id);
  std::set<std::set<std::string>> partition_one, partition_together;
  for (const auto& [c, m] : members_one) partition_one.insert(m);
  for (const auto& [c, m] : members_together) partition_together.insert(m);
  EXPECT_EQ(partition_one, partition_together);
  EXPECT_EQ(partition_one.size(), 1u);
  // The same poses relative to one submap, and both right.
  ExpectPlacedLikeTruth(*placed_one, Pointers(tiles), tiles.front());
  ExpectPlacedLikeTruth(*placed_together, Pointers(tiles), tiles.front());
  for (const SubmapCut& cut : tiles) {
    const Transform one = placed_one->at(tiles.front().id).T_component_submap.inverse() *
                          placed_one->at(cut.id).T_component_submap;
    const Transform both = placed_together->at(tiles.front().id).T_component_submap.inverse() *
                           placed_together->at(cut.id).T_component_submap;
    const bench::PlacementError apart = bench::PlacementErrorAt(both, one, cut.centroid_submap);
    EXPECT_LE(apart.rotation_deg, kRotationToleranceDeg) << cut.id;
    EXPECT_LE(apart.translation_m, TranslationTolerance()) << cut.id;
  }
}

TEST_F(AtlasE2eTest, SubmapOfAnotherBuildingStaysUnlinked) {
  SubmapOfAnotherBuildingStaysUnlinked();
}

TEST_F(AtlasE2eTest, ConcurrentUploadsEndLikeOneByOne) { ConcurrentUploadsEndLikeOneByOne(); }

// The same atlas built by an atlasd on PostgreSQL (the test binary's own server, test/pg).
class AtlasE2ePostgresTest : public AtlasE2eTest {
 protected:
  AtlasE2ePostgresTest() { backend_ = Backend::kPostgres; }
};

TEST_F(AtlasE2ePostgresTest, UnknownPosesJoinOneComponentThenRefinementKeepsThem) {
  UnknownPosesJoinThenRefinementKeepsThem();
}

TEST_F(AtlasE2ePostgresTest, SubmapOfAnotherBuildingStaysUnlinked) {
  SubmapOfAnotherBuildingStaysUnlinked();
}

TEST_F(AtlasE2ePostgresTest, ConcurrentUploadsEndLikeOneByOne) {
  ConcurrentUploadsEndLikeOneByOne();
}

}  // namespace
}  // namespace atlas::integration
