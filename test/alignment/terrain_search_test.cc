#include "terrain_search.h"

#include <gtest/gtest.h>

#include <cmath>

#include "aligner_test_util.h"
#include "atlas/alignment/aligner.h"
#include "atlas/alignment/aligner_params.h"
#include "map_cloud.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropPoints;
using testing::Move;

// The ground columns of a crop of `tree`, moved by T_out_map, at the pipeline's working
// resolution for the map (no leveling: these crops are level already).
std::vector<Eigen::Vector3f> Ground(const octomap::OcTree& tree, const Box& box,
                                    const Transform& T_out_map, double cell) {
  const std::vector<Eigen::Vector3f> points =
      VoxelDownsample(Move(CropPoints(OccupiedVoxelCentres(tree), box), T_out_map), cell);
  const std::vector<Eigen::Vector3f> normals = EstimateNormals(points, 2.5 * cell, 5, 2);
  return GroundColumns(points, normals, TerrainParams());
}

double YawErrorDeg(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * M_PI)) * 180.0 / M_PI;
}

TEST(GroundColumnsTest, KeepTheLowestHorizontalSurfaceOfEachColumn) {
  // One 0.3 m column: ground at z = 0 and 0.1, a table top at 0.8, a wall point (sideways normal)
  // below the ground; and a second column with a roof only.
  const std::vector<Eigen::Vector3f> points = {{0.1f, 0.1f, 0.0f},
                                               {0.2f, 0.2f, 0.1f},
                                               {0.1f, 0.2f, 0.8f},
                                               {0.2f, 0.1f, -1.0f},
                                               {5.1f, 5.1f, 6.0f}};
  const Eigen::Vector3f up(0, 0, 1), side(1, 0, 0);
  const std::vector<Eigen::Vector3f> normals = {up, -up, up, side, up};
  const std::vector<Eigen::Vector3f> ground = GroundColumns(points, normals, TerrainParams());
  ASSERT_EQ(ground.size(), 2u);
  EXPECT_NEAR(ground[0].z(), 0.05f, 1e-5f);
  EXPECT_NEAR(ground[0].x(), 0.15f, 1e-5f);
  EXPECT_NEAR(ground[1].z(), 6.0f, 1e-5f);
}

TEST(TerrainSearchTest, FindsTheCampusEastPoseFromTheGroundAlone) {
  const Transform T_model_map = testing::CampusEastModelFromMap();
  const auto scene =
      Ground(testing::FrCampus(), testing::CampusEastSceneBox(), Transform::Identity(), 0.2);
  const auto model = Ground(testing::FrCampus(), testing::CampusEastModelBox(), T_model_map, 0.2);
  const Transform truth = T_model_map.inverse();
  YawHypothesis probe;
  probe.yaw = std::atan2(truth.linear()(1, 0), truth.linear()(0, 0));
  probe.translation = truth.translation().head<2>();
  const std::vector<YawHypothesis> probes = {probe};
  TerrainSearchStats stats;
  const std::vector<YawHypothesis> peaks =
      TerrainSearcher(TerrainParams())
          .Search(
              scene, model, 2, [] { return true; }, &stats, &probes);
  EXPECT_EQ(stats.yaw_steps, 120);
  EXPECT_GT(std::min(stats.scene_signal, stats.model_signal), TerrainParams().min_signal);
  ASSERT_FALSE(peaks.empty());
  // The best peak is the truth, to half the search's 3 degree yaw step and a few cells.
  EXPECT_LT(YawErrorDeg(peaks[0].yaw, probe.yaw), 1.6);
  EXPECT_LT((peaks[0].translation - probe.translation).norm(), 3.0);
  ASSERT_EQ(stats.probe_scores.size(), 1u);
  EXPECT_GT(stats.probe_scores[0], 0.5 * peaks[0].score);
  // And stands clear of every distinct other peak.
  for (size_t i = 1; i < peaks.size(); ++i) {
    if (YawErrorDeg(peaks[i].yaw, probe.yaw) < 5.0) continue;
    EXPECT_LT(peaks[i].score, 0.7 * peaks[0].score) << "peak " << i;
  }
}

TEST(TerrainSearchTest, FlatIndoorFloorsCarryTooLittleSlopeToSearch) {
  const Transform T_model_map = testing::MakePose(75, 0, 0, Eigen::Vector3d(4, -6, 0.1));
  const auto scene = Ground(testing::Geb079(), testing::GebSceneBox(), Transform::Identity(), 0.08);
  const auto model = Ground(testing::Geb079(), testing::GebModelBox(), T_model_map, 0.08);
  ASSERT_FALSE(scene.empty());
  TerrainSearchStats stats;
  const std::vector<YawHypothesis> peaks = TerrainSearcher(TerrainParams())
                                               .Search(
                                                   scene, model, 2, [] { return true; }, &stats);
  EXPECT_TRUE(peaks.empty());
  EXPECT_EQ(stats.yaw_steps, 0);
  EXPECT_LT(std::min(stats.scene_signal, stats.model_signal), TerrainParams().min_signal);
}

TEST(TerrainSearchTest, StopsWhenAskedTo) {
  const auto scene =
      Ground(testing::FrCampus(), testing::CampusEastSceneBox(), Transform::Identity(), 0.2);
  const auto model = Ground(testing::FrCampus(), testing::CampusEastModelBox(),
                            testing::CampusEastModelFromMap(), 0.2);
  TerrainSearchStats stats;
  TerrainSearcher(TerrainParams())
      .Search(
          scene, model, 2, [] { return false; }, &stats);
  EXPECT_TRUE(stats.stopped_early);
}

// The whole default pipeline on the campus east crops: the pose comes from the terrain stage.
TEST(TerrainPipelineTest, AlignsTheCampusEastPairThatWallsAloneCannot) {
  const Transform T_model_map = testing::CampusEastModelFromMap();
  const auto scene =
      testing::CropMove(testing::FrCampus(), testing::CampusEastSceneBox(), Transform::Identity());
  const auto model =
      testing::CropMove(testing::FrCampus(), testing::CampusEastModelBox(), T_model_map);
  const Transform truth = T_model_map.inverse();
  AlignerParams params = testing::Unhurried();
  const AlignResult with_terrain = Aligner::Create(params)->Align(*scene, *model);
  ASSERT_TRUE(with_terrain.success) << with_terrain.reason;
  const Transform estimate(with_terrain.T_scene_model);
  EXPECT_LT(RotationErrorDeg(estimate, truth), 1.0);
  EXPECT_LT((estimate * Eigen::Vector3d(155, -65, 0) - truth * Eigen::Vector3d(155, -65, 0)).norm(),
            0.4);
  EXPECT_GT(with_terrain.scores.at("terrain_hypotheses"), 0.0);
  // The overlap is gently sloping ground: its surfaces' normals pin the pose weakly sideways
  // (constraint ratio under the limit), and the occupancy falling off around it accepts it.
  EXPECT_LT(with_terrain.scores.at("constraint_ratio"), params.yaw.verify.min_constraint_ratio);
  EXPECT_GE(with_terrain.scores.at("shift_score_drop"),
            params.yaw.verify.weak_constraint_shift_drop);
  EXPECT_GE(with_terrain.scores.at("yaw_rank"), with_terrain.scores.at("hypotheses"));

  AlignerParams ratio_only = params;
  ASSERT_TRUE(SetAlignerParam(ratio_only, "yaw.verify.weak_constraint_shift_drop", 2.0).ok());
  const AlignResult refused = Aligner::Create(ratio_only)->Align(*scene, *model);
  EXPECT_FALSE(refused.success);
  EXPECT_EQ(refused.reason_code, AlignReason::kUnconstrained) << refused.reason;

  ASSERT_TRUE(SetAlignerParam(params, "yaw.terrain.enabled", 0.0).ok());
  const AlignResult walls_only = Aligner::Create(params)->Align(*scene, *model);
  EXPECT_FALSE(walls_only.success);
  EXPECT_EQ(walls_only.scores.count("terrain_hypotheses"), 1u);
}

}  // namespace
}  // namespace atlas::alignment
