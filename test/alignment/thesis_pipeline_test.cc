#include "thesis_pipeline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <mutex>

#include "thesis_test_util.h"

namespace atlas::alignment {
namespace {

// An octree holding the occupied voxels of geb079 inside [min, max], moved by T_new_world
// (each voxel keeps its occupancy probability).
std::unique_ptr<octomap::OcTree> MovedCrop(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                                           const Eigen::Matrix4f& T_new_world) {
  const StageCloud crop = testing::Geb079Crop(min, max);
  auto tree = std::make_unique<octomap::OcTree>(testing::Geb079().getResolution());
  const StageCloud moved = TransformCloud(crop, T_new_world);
  for (size_t i = 0; i < moved.size(); ++i) {
    const Eigen::Vector3f& p = moved.points[i];
    const float log_odds =
        octomap::logodds(moved.has_probabilities() ? moved.probabilities[i] : 0.7f);
    octomap::OcTreeNode* node = tree->search(p.x(), p.y(), p.z());
    if (node == nullptr || node->getLogOdds() < log_odds) {
      tree->setNodeValue(octomap::point3d(p.x(), p.y(), p.z()), log_odds);
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

// Both maps prepared, then the pipeline, as the facade runs it.
AlignResult PrepareAndRun(std::string_view method, const octomap::OcTree& scene,
                          const octomap::OcTree& model, const ThesisParams& params,
                          const PipelineContext& context) {
  auto s = PrepareThesisMap(scene, params, 1, context);
  auto m = PrepareThesisMap(model, params, 1, context);
  EXPECT_TRUE(s.ok() && m.ok());
  if (!s.ok() || !m.ok()) return AlignResult{};
  return RunThesisPipeline(method, **s, **m, params, context);
}

TEST(ThesisPipelineTest, MethodNamesStartWithTheThesisDefault) {
  const std::vector<std::string> names = ThesisMethodNames();
  ASSERT_GE(names.size(), 5u);
  EXPECT_EQ(names.front(), "thesis-sacia-icp");
  for (const char* name :
       {"thesis-gcc-icp", "thesis-sacia-oicp", "thesis-sacia-ndt", "thesis-fpfh-sacia-icp"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
}

TEST(ThesisPipelineTest, UnknownMethodAndEmptyMapsFailWithAReason) {
  octomap::OcTree empty(0.1);
  const PipelineContext context(10.0, 1, nullptr);
  const AlignResult unknown = PrepareAndRun("thesis-magic", empty, empty, {}, context);
  EXPECT_FALSE(unknown.success);
  EXPECT_NE(unknown.reason.find("unknown"), std::string::npos);
  EXPECT_EQ(unknown.reason_code, AlignReason::kInvalidInput);
  const AlignResult none = PrepareAndRun("thesis-sacia-icp", empty, empty, {}, context);
  EXPECT_FALSE(none.success);
  EXPECT_FALSE(none.reason.empty());
  EXPECT_EQ(none.reason_code, AlignReason::kTooFewPoints);
}

TEST(ThesisPipelineTest, ZeroBudgetStopsWithAReason) {
  const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
  const auto scene = MovedCrop({-8, -7.5, -0.5}, {-2, 0, 3}, identity);
  const PipelineContext context(0.0, 1, nullptr);
  auto prepared = PrepareThesisMap(*scene, {}, 1, context);
  EXPECT_EQ(prepared.status().code(), absl::StatusCode::kDeadlineExceeded);
  // Prepared in time, aligned without time.
  const PipelineContext unhurried(300.0, 1, nullptr);
  prepared = PrepareThesisMap(*scene, {}, 1, unhurried);
  ASSERT_TRUE(prepared.ok());
  const AlignResult r = RunThesisPipeline("thesis-sacia-icp", **prepared, **prepared, {}, context);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.reason_code, AlignReason::kOutOfTime);
  EXPECT_NE(r.reason.find("time budget exhausted"), std::string::npos) << r.reason;
}

// End to end on a geb079 pair: the scene is x in [-8, 3] m, the model x in [-3, 9] m (5-6 m
// of corridor and rooms in common), moved by a moderate transform into its own frame.
TEST(ThesisPipelineTest, SacIaIcpRecoversAKnownTransformOnAGeb079Pair) {
  const Eigen::Matrix4f truth = testing::MakeTransform(30.0, 0.0, 0.0, {2.0, 1.0, 0.3});
  const auto scene = MovedCrop({-8, -7.6, -0.5}, {3, 7.5, 3}, Eigen::Matrix4f::Identity());
  const auto model = MovedCrop({-3, -7.6, -0.5}, {9, 7.5, 3}, truth.inverse());
  std::mutex mutex;  // blocks report from several threads
  std::vector<std::string> stages;
  const ProgressCallback progress = [&stages, &mutex](std::string_view stage, double) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
  };
  const PipelineContext context(300.0, 2, &progress);
  const AlignResult r = PrepareAndRun("thesis-sacia-icp", *scene, *model, {}, context);
  const Eigen::Matrix4f estimate = r.T_scene_model.cast<float>();
  const double rotation_error = testing::RotationErrorDeg(estimate, truth);
  const double translation_error = testing::TranslationError(estimate, truth);
  std::printf(
      "thesis-sacia-icp: success %d, rotation error %.3f deg, translation error %.3f m, "
      "%.1f s, reason '%s'\n",
      r.success, rotation_error, translation_error, r.total_seconds, r.reason.c_str());
  for (const auto& [name, value] : r.scores) std::printf("  score %s = %g\n", name.c_str(), value);
  for (const auto& [name, seconds] : r.stage_seconds) {
    std::printf("  stage %s %.2f s\n", name.c_str(), seconds);
  }
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.method, "thesis-sacia-icp");
  EXPECT_LT(rotation_error, 2.0);
  EXPECT_LT(translation_error, 0.15);
  for (const char* key : {"f_s", "f_s1", "f_s2", "fitness", "inliers"}) {
    EXPECT_TRUE(r.scores.count(key)) << key;
  }
  EXPECT_LT(r.scores.at("f_s1"), ThesisScoreParams{}.fs1_max);
  EXPECT_FALSE(r.stage_seconds.empty());
  EXPECT_EQ(stages.front(), "scene_features");
  // The selected pose also passed occupancy verification (our addition to 8.5.10).
  EXPECT_TRUE(r.scores.count("conflict_ratio_model"));
  EXPECT_LT(r.scores.at("conflict_ratio_model"), VerifyParams{}.max_conflict_ratio);
  EXPECT_NE(std::find(stages.begin(), stages.end(), "occupancy_verify"), stages.end());

  // The same pair with an overlap demand no pose can meet: f_s still accepts the block, the
  // occupancy check refuses it and says so.
  ThesisParams strict;
  strict.verify.min_overlap_fraction = 0.99;
  const PipelineContext quiet(300.0, 2, nullptr);
  const AlignResult refused = PrepareAndRun("thesis-sacia-icp", *scene, *model, strict, quiet);
  EXPECT_FALSE(refused.success);
  EXPECT_EQ(refused.reason_code, AlignReason::kNoOverlap);
  EXPECT_NE(refused.reason.find("occupancy verification refused"), std::string::npos)
      << refused.reason;
  EXPECT_NE(refused.reason.find("overlap too small"), std::string::npos) << refused.reason;
}

}  // namespace
}  // namespace atlas::alignment
