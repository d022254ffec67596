#include "height_search.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "map_cloud.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropPoints;
using testing::Geb079;
using testing::MakePose;
using testing::Move;

// A real crop: the model box of geb079 moved by yaw 30 deg and (1.5, -2, -0.7) m; the scene is
// the scene box. The height search, given the true yaw and x-y, must find the true 0.7 m.
TEST(HeightSearchTest, FindsTheHeightOfAMovedRealCrop) {
  const std::vector<Eigen::Vector3f> occupied = OccupiedVoxelCentres(Geb079());
  const std::vector<Eigen::Vector3f> scene =
      VoxelDownsample(CropPoints(occupied, testing::GebSceneBox()), 0.1);
  const std::vector<Eigen::Vector3f> scene_normals = EstimateNormals(scene, 0.25, 5, 2);
  const Transform T_model_map = MakePose(30.0, 0.0, 0.0, Eigen::Vector3d(1.5, -2.0, -0.7));
  const std::vector<Eigen::Vector3f> model =
      Move(VoxelDownsample(CropPoints(occupied, testing::GebModelBox()), 0.1), T_model_map);
  const std::vector<Eigen::Vector3f> model_normals = EstimateNormals(model, 0.25, 5, 2);
  const Transform truth = T_model_map.inverse();  // T_scene_model
  const double yaw = std::atan2(truth.linear()(1, 0), truth.linear()(0, 0));

  const HeightSearcher searcher(scene, scene_normals, 0.1, HeightParams{});
  const std::vector<HeightPeak> peaks =
      searcher.Search(model, model_normals, yaw, truth.translation().head<2>());
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_NEAR(peaks[0].dz, truth.translation().z(), 0.1);
  EXPECT_GT(peaks[0].support, 0.0);
}

// Horizontal grid of points at height z over [x0, x1] x [0, 4], normals up.
void AddFloor(double x0, double x1, double z, std::vector<Eigen::Vector3f>* points,
              std::vector<Eigen::Vector3f>* normals) {
  for (double x = x0; x < x1; x += 0.1) {
    for (double y = 0.0; y < 4.0; y += 0.1) {
      points->emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      normals->push_back(Eigen::Vector3f::UnitZ());
    }
  }
}

// A scene with a ground floor and a terrace 2 m up; a model floor spanning both. Asked for two
// peaks, the search returns the larger shared floor first and the terrace second; asked for
// one, only the first.
TEST(HeightSearchTest, ReturnsSeparatedPeaksBestFirst) {
  std::vector<Eigen::Vector3f> scene, scene_normals, model, model_normals;
  AddFloor(0.05, 6.0, 0.0, &scene, &scene_normals);
  AddFloor(6.05, 9.0, 2.0, &scene, &scene_normals);
  AddFloor(0.05, 9.0, 0.5, &model, &model_normals);

  HeightParams params;
  params.peaks = 2;
  const HeightSearcher two(scene, scene_normals, 0.1, params);
  const std::vector<HeightPeak> peaks = two.Search(model, model_normals, 0.0, {0.0, 0.0});
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].dz, -0.5, 0.06);
  EXPECT_NEAR(peaks[1].dz, 1.5, 0.06);
  EXPECT_GT(peaks[0].support, peaks[1].support);

  params.peaks = 1;
  const HeightSearcher one(scene, scene_normals, 0.1, params);
  EXPECT_EQ(one.Search(model, model_normals, 0.0, {0.0, 0.0}).size(), 1u);

  // A model away from every scene column finds no height.
  EXPECT_TRUE(one.Search(model, model_normals, 0.0, {100.0, 0.0}).empty());
}

}  // namespace
}  // namespace atlas::alignment
