#include "occupancy_verifier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "map_cloud.h"
#include "point_to_plane_icp.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropMove;
using testing::MakePose;

struct VerifyFixture {
  std::unique_ptr<octomap::OcTree> scene, model;
  std::unique_ptr<OccupancyGrid> scene_grid, model_grid;
  std::vector<Eigen::Vector3f> scene_sample, model_sample;
  size_t scene_total = 0, model_total = 0;

  VerifyFixture(const octomap::OcTree& map, const Box& scene_box, const Box& model_box) {
    scene = CropMove(map, scene_box, Transform::Identity());
    model = CropMove(map, model_box, Transform::Identity());
    scene_grid = std::make_unique<OccupancyGrid>(*scene, 80e6);
    model_grid = std::make_unique<OccupancyGrid>(*model, 80e6);
    const auto s = OccupiedVoxelCentres(*scene);
    const auto m = OccupiedVoxelCentres(*model);
    scene_total = s.size();
    model_total = m.size();
    scene_sample = Subsample(s, 60000);
    model_sample = Subsample(m, 60000);
  }
  Verification Verify(const Transform& T_scene_model, VerifyParams params = {}) const {
    return OccupancyVerifier(params).Verify({scene_grid.get(), &scene_sample, scene_total},
                                            {model_grid.get(), &model_sample, model_total},
                                            T_scene_model);
  }
};

// fr_079's corridor repeats about 16.5 m along x: the truth passes, the repeat is rejected by
// the occupied-in-free conflict (field notes of the design guide).
TEST(OccupancyVerifierTest, AcceptsTruthRejectsCorridorRepeat) {
  const auto map = testing::LoadTree("fr_079.bt");
  const VerifyFixture f(
      *map, Box::FromCorners(Eigen::Vector3d(-9.8, -10, -0.5), Eigen::Vector3d(12, 8.3, 3)),
      Box::FromCorners(Eigen::Vector3d(8, -10, -0.5), Eigen::Vector3d(30, 8.3, 3)));
  const Verification truth = f.Verify(Transform::Identity());
  EXPECT_TRUE(truth.passes) << truth.failure;
  EXPECT_LT(truth.conflict_ratio_model, 0.05);
  EXPECT_LT(truth.conflict_ratio_scene, 0.05);
  EXPECT_GT(truth.agree_ms, 1000);
  // The model (x in [8, 30]) moved 16.5 m west lies over the scene's corridor.
  const Verification repeat = f.Verify(MakePose(0, 0, 0, Eigen::Vector3d(-16.5, 0, 0)));
  EXPECT_FALSE(repeat.passes);
  EXPECT_GT(std::max(repeat.conflict_ratio_model, repeat.conflict_ratio_scene), 0.1);
  EXPECT_GT(repeat.conflict_ms, 1000);
  EXPECT_LT(repeat.score, truth.score);
  EXPECT_FALSE(repeat.failure.empty());
  // A 180-degree flip about the overlap's centre is rejected too.
  const Transform flip = Transform(Eigen::Translation3d(10, 0, 0)) *
                         MakePose(180, 0, 0, Eigen::Vector3d::Zero()) *
                         Transform(Eigen::Translation3d(-10, 0, 0));
  EXPECT_FALSE(f.Verify(flip).passes);
}

// The pipeline's samples come from MakeVerifyData in curve order (for the grid's cache); the
// counts are those of the same sample in random order, for the truth and for a wrong pose.
TEST(OccupancyVerifierTest, SampleOrderChangesNoCount) {
  const auto map = testing::LoadTree("fr_079.bt");
  const VerifyFixture f(
      *map, Box::FromCorners(Eigen::Vector3d(-9.8, -10, -0.5), Eigen::Vector3d(12, 8.3, 3)),
      Box::FromCorners(Eigen::Vector3d(8, -10, -0.5), Eigen::Vector3d(30, 8.3, 3)));
  const VerifyData scene = MakeVerifyData(*f.scene, OccupiedVoxelCentres(*f.scene), {});
  const VerifyData model = MakeVerifyData(*f.model, OccupiedVoxelCentres(*f.model), {});
  ASSERT_EQ(testing::SortedCoordinates(scene.sample), testing::SortedCoordinates(f.scene_sample));
  ASSERT_NE(scene.sample, f.scene_sample);
  for (const Transform& T :
       {Transform::Identity(), MakePose(0, 0, 0, Eigen::Vector3d(-16.5, 0, 0))}) {
    const Verification curve = OccupancyVerifier({}).Verify(scene.view(), model.view(), T);
    const Verification random = f.Verify(T);
    EXPECT_EQ(curve.agree_ms, random.agree_ms);
    EXPECT_EQ(curve.conflict_ms, random.conflict_ms);
    EXPECT_EQ(curve.agree_sm, random.agree_sm);
    EXPECT_EQ(curve.conflict_sm, random.conflict_sm);
    EXPECT_EQ(curve.passes, random.passes);
  }
}

// Two crops that share nothing: overlaying them by any shift conflicts or agrees too little.
TEST(OccupancyVerifierTest, RejectsANonOverlappingPair) {
  const VerifyFixture f(
      testing::Geb079(),
      Box::FromCorners(Eigen::Vector3d(-8, -7.6, -0.5), Eigen::Vector3d(4, 7.5, 3)),
      Box::FromCorners(Eigen::Vector3d(16, -7.6, -0.5), Eigen::Vector3d(30, 7.5, 3)));
  const Verification identity = f.Verify(Transform::Identity());
  EXPECT_FALSE(identity.passes);
  EXPECT_NE(identity.failure.find("overlap"), std::string::npos) << identity.failure;
  for (const double shift : {-20.0, -22.0, -24.0}) {
    EXPECT_FALSE(f.Verify(MakePose(0, 0, 0, Eigen::Vector3d(shift, 0, 0))).passes) << shift;
  }
}

// The margins are parameters: a zero conflict limit rejects even the truth.
TEST(OccupancyVerifierTest, ThresholdsAreParameters) {
  const VerifyFixture f(testing::Geb079(), testing::GebSceneBox(), testing::GebModelBox());
  VerifyParams strict;
  strict.min_overlap_fraction = 0.99;
  const Verification v = f.Verify(Transform::Identity(), strict);
  EXPECT_FALSE(v.passes);
  EXPECT_NE(v.failure.find("overlap too small"), std::string::npos) << v.failure;
  EXPECT_TRUE(f.Verify(Transform::Identity()).passes);
  std::map<std::string, double> scores;
  v.ExportScores(&scores);
  EXPECT_EQ(scores.count("conflict_ratio_model"), 1u);
  EXPECT_EQ(scores.count("overlap_scene"), 1u);
}

TEST(OccupancyGridTest, KnowsFreeOccupiedAndUnknown) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  for (int i = 0; i < 5; ++i) tree.updateNode(octomap::point3d(0.55f, 0.05f, 0.05f), false);
  const OccupancyGrid grid(tree, 1e6);
  EXPECT_TRUE(grid.At(Eigen::Vector3f(0.05f, 0.05f, 0.05f)) & OccupancyGrid::kOccupied);
  EXPECT_TRUE(grid.At(Eigen::Vector3f(0.55f, 0.05f, 0.05f)) & OccupancyGrid::kFree);
  EXPECT_FALSE(grid.At(Eigen::Vector3f(0.55f, 0.05f, 0.05f)) & OccupancyGrid::kNearOccupied);
  EXPECT_EQ(grid.At(Eigen::Vector3f(5.0f, 5.0f, 5.0f)), 0);
}

}  // namespace
}  // namespace atlas::alignment
