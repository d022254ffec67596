#include "gravity_leveling.h"

#include <gtest/gtest.h>

#include <cmath>

#include "map_cloud.h"
#include "yaw_map.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropPoints;
using testing::Geb079;
using testing::MakePose;
using testing::Move;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

std::vector<Eigen::Vector3f> WorkingCloud(const std::vector<Eigen::Vector3f>& points) {
  return VoxelDownsample(points, 0.1);
}

LevelingResult Level(const std::vector<Eigen::Vector3f>& cloud) {
  return GravityLeveler(LevelingParams{}).Estimate(EstimateNormals(cloud, 0.25, 5, 2));
}

class GravityLevelingTest : public ::testing::TestWithParam<std::pair<double, double>> {};

// A known tilt of a real crop is recovered within 0.5 degrees: the up vector estimated on the
// tilted crop equals the tilt applied to the up vector of the untilted crop.
TEST_P(GravityLevelingTest, RecoversKnownTilt) {
  const auto [roll, pitch] = GetParam();
  const std::vector<Eigen::Vector3f> crop =
      CropPoints(OccupiedVoxelCentres(Geb079()), testing::GebSceneBox());
  ASSERT_GT(crop.size(), 10000u);
  const LevelingResult flat = Level(WorkingCloud(crop));
  ASSERT_TRUE(flat.leveled);
  const Transform tilt = MakePose(37.0, roll, pitch, Eigen::Vector3d(1, 2, 3));
  const LevelingResult tilted = Level(WorkingCloud(Move(crop, tilt)));
  ASSERT_TRUE(tilted.leveled);
  EXPECT_LT(AngleDeg(tilted.up_map, tilt.rotation() * flat.up_map), 0.5);
  // Leveling removes the tilt: R_level maps the true up (tilt * flat up) onto z.
  EXPECT_LT(
      AngleDeg(tilted.R_level_map * (tilt.rotation() * flat.up_map), Eigen::Vector3d::UnitZ()),
      0.5);
  EXPECT_NEAR(tilted.tilt_deg, AngleDeg(tilt.rotation() * flat.up_map, Eigen::Vector3d::UnitZ()),
              0.5);
}

INSTANTIATE_TEST_SUITE_P(Tilts, GravityLevelingTest,
                         ::testing::Values(std::make_pair(4.0, -3.0), std::make_pair(-5.0, 5.0),
                                           std::make_pair(0.0, 2.0)));

// Without a floor (the thesis's crops start at z = 0): walls alone still level the map.
TEST(GravityLevelingNoFloorTest, WallsAloneSuffice) {
  const Box no_floor =
      Box::FromCorners(Eigen::Vector3d(-8, -7.6, 0.3), Eigen::Vector3d(10, 7.5, 2.0));
  const std::vector<Eigen::Vector3f> crop = CropPoints(OccupiedVoxelCentres(Geb079()), no_floor);
  const LevelingResult flat = Level(WorkingCloud(crop));
  ASSERT_TRUE(flat.leveled);
  const Transform tilt = MakePose(0.0, 3.0, 4.0, Eigen::Vector3d::Zero());
  const LevelingResult tilted = Level(WorkingCloud(Move(crop, tilt)));
  ASSERT_TRUE(tilted.leveled);
  EXPECT_LT(AngleDeg(tilted.up_map, tilt.rotation() * flat.up_map), 0.5);
  EXPECT_GT(tilted.wall_normals, 1000);
}

// Outdoors (fr_campus, 20 cm voxels: open ground, trees and a few facades) a tilt of 5.1 deg is
// found as the map is prepared for alignment: the crop is tilted as an octree (re-voxelised, as
// a robot's own map would be), and the up vector found on it is the tilted up vector of the
// untilted crop within a degree, not a fraction of the tilt.
TEST(GravityLevelingOutdoorTest, RecoversAFiveDegreeTiltOfCampusGround) {
  const YawSearchParams params;
  const PipelineContext context(600.0, 2, nullptr);
  const std::unique_ptr<octomap::OcTree> flat_tree =
      testing::CropMove(testing::FrCampus(), testing::CampusEastSceneBox(), Transform::Identity());
  const Transform tilt = MakePose(37.0, 4.0, -3.2, Eigen::Vector3d(0.3, 0.2, 0.1));
  const std::unique_ptr<octomap::OcTree> tilted_tree =
      testing::CropMove(testing::FrCampus(), testing::CampusEastSceneBox(), tilt);
  auto flat = PrepareYawMap(*flat_tree, params, 2, context);
  auto tilted = PrepareYawMap(*tilted_tree, params, 2, context);
  ASSERT_TRUE(flat.ok() && tilted.ok());
  ASSERT_TRUE((*flat)->leveling.leveled && (*tilted)->leveling.leveled);
  const Eigen::Vector3d expected = tilt.rotation() * (*flat)->leveling.up_map;
  EXPECT_NEAR(AngleDeg(expected, Eigen::Vector3d::UnitZ()), 5.1, 1.5);
  EXPECT_LT(AngleDeg((*tilted)->leveling.up_map, expected), 1.0);
}

TEST(GravityLevelingEdgeTest, TooFewNormalsLeaveTheMapAlone) {
  std::vector<Eigen::Vector3f> normals(10, Eigen::Vector3f::UnitX());
  const LevelingResult result = GravityLeveler(LevelingParams{}).Estimate(normals);
  EXPECT_FALSE(result.leveled);
  EXPECT_TRUE(result.R_level_map.isApprox(Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace atlas::alignment
