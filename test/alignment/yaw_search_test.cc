#include "yaw_search.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gravity_leveling.h"
#include "map_cloud.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropPoints;
using testing::Geb079;
using testing::MakePose;
using testing::Move;

// A leveled map at the working resolution, built from (moved) geb079 crops.
struct StageMap {
  std::vector<Eigen::Vector3f> points, normals, free_columns;
  LeveledMap view() const { return {&points, &normals, &free_columns, 0.2, 0.08}; }
};

StageMap MakeMap(const Box& box, const Transform& T_out_map) {
  static const std::vector<Eigen::Vector3f> occupied = OccupiedVoxelCentres(Geb079());
  static const std::vector<Eigen::Vector3f> free = FreeSamples(Geb079(), 0.2);
  StageMap map;
  // The working resolution of the pipeline for an 8 cm map: its own resolution.
  map.points = Move(CropPoints(occupied, box), T_out_map);
  map.normals = EstimateNormals(map.points, 0.2, 5, 2);
  map.free_columns = FreeColumns(Move(CropPoints(free, box), T_out_map), 0.2);
  return map;
}

double YawErrorDeg(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * M_PI)) * 180.0 / M_PI;
}

// T_scene_model's yaw and x-y of the crops with the model moved by yaw_deg, and the search's
// best peaks under `params`.
struct SearchRun {
  double truth_yaw = 0.0;
  Eigen::Vector2d truth_xy = Eigen::Vector2d::Zero();
  std::vector<YawHypothesis> peaks;
  YawSearchStats stats;
};

SearchRun RunSearch(double yaw_deg, const CorrelationParams& params) {
  // Model frame: p_model = T_model_map p_map (gravity-aligned, so a yaw and a shift only).
  const Transform T_model_map = MakePose(yaw_deg, 0, 0, Eigen::Vector3d(7.0, -12.0, 0.4));
  const StageMap scene = MakeMap(testing::GebSceneBox(), Transform::Identity());
  const StageMap model = MakeMap(testing::GebModelBox(), T_model_map);
  SearchRun run;
  run.peaks = YawSearcher(params).Search(
      scene.view(), model.view(), 2, [] { return true; }, &run.stats);
  const Transform truth = T_model_map.inverse();  // T_scene_model
  run.truth_yaw = std::atan2(truth.linear()(1, 0), truth.linear()(0, 0));
  run.truth_xy = truth.translation().head<2>();
  return run;
}

void ExpectTopPeakIsTheTruth(const SearchRun& run) {
  ASSERT_FALSE(run.peaks.empty());
  EXPECT_LT(YawErrorDeg(run.peaks[0].yaw, run.truth_yaw), 2.5);
  EXPECT_LT((run.peaks[0].translation - run.truth_xy).norm(), 0.4);
  for (size_t i = 1; i < run.peaks.size(); ++i) {
    EXPECT_LE(run.peaks[i].score, run.peaks[i - 1].score);
  }
}

class YawSearchTest : public ::testing::TestWithParam<double> {};

// The right yaw and x-y come out as the top peak for any yaw (no yaw prior), every yaw searched
// at the full resolution (no coarse pass).
TEST_P(YawSearchTest, TopPeakIsTheTruth) {
  CorrelationParams exhaustive;
  exhaustive.coarse_factor = 1;
  const SearchRun run = RunSearch(GetParam(), exhaustive);
  EXPECT_EQ(run.stats.coarse_yaw_steps, 0);
  EXPECT_EQ(run.stats.yaw_steps, 180);
  ExpectTopPeakIsTheTruth(run);
}

// By default, images of building-sized crops (at least 128 x 128 cells) get the coarse pass: all
// 90 coarse yaws are tried and only the fine yaws around the best 16 are searched at the full
// resolution, and the truth still comes out on top.
TEST_P(YawSearchTest, CoarseToFineKeepsTheTruthOnTop) {
  const SearchRun run = RunSearch(GetParam(), CorrelationParams{});
  EXPECT_GE(run.stats.grid_x * run.stats.grid_y, CorrelationParams{}.coarse_min_cells);
  EXPECT_EQ(run.stats.coarse_yaw_steps, 90);
  EXPECT_GT(run.stats.yaw_steps, 90);
  EXPECT_LE(run.stats.yaw_steps, 90 + 3 * 16);
  ExpectTopPeakIsTheTruth(run);
}

INSTANTIATE_TEST_SUITE_P(Yaws, YawSearchTest, ::testing::Values(35.0, 127.0, 200.0, 301.0));

// Free space is what tells the truth from the corridor repeat: the free-space penalty lowers
// a shifted pose's score relative to the truth's.
TEST(YawSearchFreeSpaceTest, FreeSpacePenalisesAShiftAlongTheCorridor) {
  const StageMap scene = MakeMap(testing::GebSceneBox(), Transform::Identity());
  const StageMap model = MakeMap(testing::GebModelBox(), Transform::Identity());
  YawHypothesis truth, shifted;
  shifted.translation = Eigen::Vector2d(-8.0, 0.0);
  const std::vector<YawHypothesis> probes = {truth, shifted};
  CorrelationParams with_free;
  CorrelationParams without_free;
  without_free.free_penalty = 0;
  without_free.reverse_free_penalty = 0;
  YawSearchStats a, b;
  YawSearcher(with_free).Search(
      scene.view(), model.view(), 2, [] { return false; }, &a, &probes);
  YawSearcher(without_free)
      .Search(
          scene.view(), model.view(), 2, [] { return false; }, &b, &probes);
  ASSERT_EQ(a.probe_scores.size(), 2u);
  ASSERT_EQ(b.probe_scores.size(), 2u);
  EXPECT_GT(a.probe_scores[0], a.probe_scores[1]);
  // The penalty costs the wrong pose more than the right one.
  EXPECT_GT(b.probe_scores[1] - a.probe_scores[1], b.probe_scores[0] - a.probe_scores[0]);
  EXPECT_TRUE(a.stopped_early);  // keep_going said no: no yaw was searched
}

TEST(YawSearchEdgeTest, EmptyMapGivesNoHypothesis) {
  const StageMap scene = MakeMap(testing::GebSceneBox(), Transform::Identity());
  StageMap empty;
  EXPECT_TRUE(YawSearcher(CorrelationParams{})
                  .Search(
                      scene.view(), empty.view(), 1, [] { return true; }, nullptr)
                  .empty());
}

// A run of free samples in one leveled column is one entry: the columns come out as with every
// sample on its own, on geb079 tilted by 3 degrees (so that some runs cross columns).
TEST(FreeColumnBuilderTest, RunsGiveTheColumnsOfTheirSamples) {
  const double cell = 0.16;  // two voxels: leaves of several cells come as runs
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(3.0f * M_PI / 180.0f, Eigen::Vector3f(1, 2, 0).normalized())
          .toRotationMatrix();
  FreeColumnBuilder by_run(cell), by_sample(cell);
  size_t runs = 0, samples = 0, longer_runs = 0;
  ForEachFreeRun(Geb079(), cell, [&](const FreeRun& run) {
    by_run.Add(R, run);
    for (int k = 0; k < run.count; ++k) by_sample.Add(R * run.Sample(k));
    ++runs;
    samples += run.count;
    if (run.count > 1) ++longer_runs;
  });
  EXPECT_GT(longer_runs, 1000u);
  EXPECT_LT(runs, samples);
  const std::vector<Eigen::Vector3f> a = by_run.Columns(), b = by_sample.Columns();
  ASSERT_EQ(a.size(), b.size());
  Eigen::Vector3d sum_a = Eigen::Vector3d::Zero(), sum_b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) {
    sum_a += Eigen::Vector3d(a[i].x() * a[i].z(), a[i].y() * a[i].z(), a[i].z());
    sum_b += Eigen::Vector3d(b[i].x() * b[i].z(), b[i].y() * b[i].z(), b[i].z());
  }
  EXPECT_DOUBLE_EQ(sum_a.z(), static_cast<double>(samples));
  EXPECT_DOUBLE_EQ(sum_b.z(), static_cast<double>(samples));
  EXPECT_LT((sum_a - sum_b).head<2>().norm(), 1e-6 * samples);
}

}  // namespace
}  // namespace atlas::alignment
