#include "atlas/alignment/aligner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>

#include "aligner_test_util.h"
#include "atlas/alignment/aligner_params.h"
#include "atlas/alignment/frames.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropMove;
using testing::MakePose;
using testing::Pair;
using testing::ReadOt;
using testing::Unhurried;

// Create() must accept the parameters the tests use.
Aligner Make(const AlignerParams& params = Unhurried()) {
  absl::StatusOr<Aligner> aligner = Aligner::Create(params);
  EXPECT_TRUE(aligner.ok()) << aligner.status();
  return *std::move(aligner);
}

void ExpectPose(const AlignResult& result, const Transform& truth, double max_rot_deg,
                double max_trans) {
  std::string scores;
  for (const auto& [key, value] : result.scores) scores += " " + key + "=" + std::to_string(value);
  ASSERT_TRUE(result.success) << "reason: " << result.reason << "; scores:" << scores;
  EXPECT_TRUE(result.reason.empty());
  EXPECT_EQ(result.reason_code, AlignReason::kNone);
  const Transform estimate(result.T_scene_model);
  EXPECT_LT(RotationErrorDeg(estimate, truth), max_rot_deg);
  EXPECT_LT(TranslationError(estimate, truth), max_trans);
}

TEST(AlignerTest, AlignsAGeb079Pair) {
  const Aligner aligner = Make();
  const AlignResult result = aligner.Align(*Pair().scene, *Pair().model);
  ExpectPose(result, Pair().truth, 1.0, 0.16);  // 2 x resolution (8 cm)
  EXPECT_EQ(result.method, "default");
  EXPECT_GT(result.total_seconds, 0.0);
  std::vector<std::string> stages;
  for (const auto& [name, seconds] : result.stage_seconds) {
    stages.push_back(name);
    EXPECT_GE(seconds, 0.0);
  }
  for (const char* stage : {"prepare", "yaw_search", "icp_verify"}) {
    EXPECT_NE(std::find(stages.begin(), stages.end(), stage), stages.end()) << stage;
  }
  EXPECT_LT(result.scores.at("conflict_ratio_model"), 0.1);
  EXPECT_GT(result.scores.at("overlap_model"), 0.03);
  // The typed fields repeat the scores they stand for.
  EXPECT_GT(result.overlap, 0.03);
  EXPECT_DOUBLE_EQ(result.verification_score, result.scores.at("score"));
  EXPECT_DOUBLE_EQ(result.runner_up_score, result.scores.at("second_score"));
}

// Hypotheses that are hopeless after the coarse ICP levels skip the finest one; the winner is
// never among them, so the answer is the one the full ICP of every hypothesis gives.
TEST(AlignerTest, SkippingTheFinestLevelKeepsTheAnswer) {
  AlignerParams full_params = Unhurried();
  ASSERT_TRUE(SetAlignerParam(full_params, "yaw.icp.skip_finest", std::string_view("false")).ok());
  const AlignResult skipping = Make().Align(*Pair().scene, *Pair().model);
  const AlignResult full = Make(full_params).Align(*Pair().scene, *Pair().model);
  ExpectPose(skipping, Pair().truth, 1.0, 0.16);
  ExpectPose(full, Pair().truth, 1.0, 0.16);
  EXPECT_GT(skipping.scores.at("finest_skipped"), 0);
  EXPECT_EQ(full.scores.at("finest_skipped"), 0);
  EXPECT_TRUE(skipping.T_scene_model.isApprox(full.T_scene_model, 1e-9));
  EXPECT_DOUBLE_EQ(skipping.verification_score, full.verification_score);
  EXPECT_DOUBLE_EQ(skipping.runner_up_score, full.runner_up_score);
}

// The facade makes the smaller map the scene; the answer is always in the caller's terms.
TEST(AlignerTest, SwappedInputsGiveTheInverse) {
  const Aligner aligner = Make();
  const AlignResult forward = aligner.Align(*Pair().scene, *Pair().model);
  const AlignResult backward = aligner.Align(*Pair().model, *Pair().scene);
  ExpectPose(forward, Pair().truth, 1.0, 0.16);
  ExpectPose(backward, Pair().truth.inverse(), 1.0, 0.16);
  EXPECT_NE(forward.scores.at("swapped"), backward.scores.at("swapped"));
}

// The thesis's own pair (Table 8.1, last row): within 0.5 degrees and 5 cm.
TEST(AlignerTest, ThesisPairFr079T1) {
  const auto scene = ReadOt("fr_079_t1/scene.ot");
  const auto model = ReadOt("fr_079_t1/model.ot");
  ASSERT_NE(scene, nullptr);
  ASSERT_NE(model, nullptr);
  std::mutex mutex;
  std::vector<std::pair<std::string, double>> progress;
  AlignOptions options;
  options.progress = [&](std::string_view stage, double fraction) {
    std::lock_guard<std::mutex> lock(mutex);
    progress.emplace_back(std::string(stage), fraction);
  };
  const AlignResult result = Make().Align(*scene, *model, options);
  ExpectPose(result, testing::Fr079T1Truth(), 0.5, 0.05);
  ASSERT_GE(progress.size(), 3u);
  for (size_t i = 1; i < progress.size(); ++i)
    EXPECT_GE(progress[i].second, progress[i - 1].second);
  EXPECT_DOUBLE_EQ(progress.back().second, 1.0);
}

// An outdoor 20 cm pair 150-230 m from the map origin (New College quad, 30 m shared, yaw 100
// deg, roll 2 deg). A pose tilted by 0.7 deg here still agrees with the occupancy in the overlap
// but is 1.8 m off at the origin, which is what ICP linearised about the origin used to return.
TEST(AlignerTest, OutdoorPairFarFromTheOriginKeepsItsTilt) {
  const auto map = testing::LoadTree("new_college.bt");
  const Transform T_model_map = MakePose(100.0, 2.0, 0.0, Eigen::Vector3d(5.0, 5.0, 0.2));
  const auto scene =
      CropMove(*map, Box::FromCorners(Eigen::Vector3d(-14, 150, 7.5), Eigen::Vector3d(60, 227, 41)),
               Transform::Identity());
  const auto model =
      CropMove(*map, Box::FromCorners(Eigen::Vector3d(30, 150, 7.5), Eigen::Vector3d(110, 227, 41)),
               T_model_map);
  const AlignResult result = Make().Align(*scene, *model);
  ExpectPose(result, T_model_map.inverse(), 0.3, 2 * map->getResolution());
}

TEST(AlignerTest, NonOverlappingPairIsRejected) {
  const auto scene =
      CropMove(testing::Geb079(),
               Box::FromCorners(Eigen::Vector3d(-8, -7.6, -0.5), Eigen::Vector3d(4, 7.5, 3)),
               Transform::Identity());
  const auto model =
      CropMove(testing::Geb079(),
               Box::FromCorners(Eigen::Vector3d(16, -7.6, -0.5), Eigen::Vector3d(31, 7.5, 3)),
               MakePose(70.0, 2.0, 1.0, Eigen::Vector3d(-3, 4, 0.1)));
  const AlignResult result = Make().Align(*scene, *model);
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.reason.empty());
  EXPECT_FALSE(result.stage_seconds.empty());
  EXPECT_NE(result.reason_code, AlignReason::kNone);
  EXPECT_NE(result.reason_code, AlignReason::kOutOfTime);
}

// A synthetic room piece at 10 cm: an occupied floor (z = 0) over x in [0, 4] m, y in
// [y0, y1], free space above it up to 2.4 m, closed by a wall at x = 0 and, with `corner`, by a
// second wall at y = y0. Moved by T_out_room.
std::unique_ptr<octomap::OcTree> SyntheticRoom(double y0, double y1, bool corner,
                                               const Transform& T_out_room) {
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  const auto at = [&](double x, double y, double z) {
    const Eigen::Vector3d p = T_out_room * Eigen::Vector3d(x, y, z);
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                            static_cast<float>(p.z()));
  };
  for (double x = 0.05; x < 4.0; x += 0.1) {
    for (double y = y0 + 0.05; y < y1; y += 0.1) {
      for (double z = 0.05; z < 2.5; z += 0.1) {
        const bool wall = x < 0.1 || (corner && y < y0 + 0.1) || z < 0.1;
        tree->updateNode(at(x, y, z), wall);
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

// "A wrong merge is worse than no merge": a floor and one wall let the model slide along the
// wall with the same occupancy agreement, so the pose must be refused as unconstrained; with a
// second wall (a corner) the same pair is pinned down and accepted.
TEST(AlignerTest, SingleWallPairIsRejectedAsUnconstrained) {
  const Transform T_model_room = MakePose(30.0, 0.0, 0.0, Eigen::Vector3d(1.0, -0.5, 0.2));
  const auto scene = SyntheticRoom(0.0, 4.0, false, Transform::Identity());
  const auto model = SyntheticRoom(0.3, 3.7, false, T_model_room);
  const AlignResult result = Make().Align(*scene, *model);
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.reason.find("not constrained"), std::string::npos) << result.reason;
  EXPECT_EQ(result.reason_code, AlignReason::kUnconstrained);
  // The eigenvalue ratio alone refuses it (shifted re-verification off).
  AlignerParams eigen_only = Unhurried();
  eigen_only.yaw.verify.shift_cells = 0.0;
  const AlignResult by_eigen = Make(eigen_only).Align(*scene, *model);
  EXPECT_FALSE(by_eigen.success);
  EXPECT_NE(by_eigen.reason.find("constraint ratio"), std::string::npos) << by_eigen.reason;
  EXPECT_EQ(by_eigen.reason_code, AlignReason::kUnconstrained);
}

TEST(AlignerTest, CornerPairIsAccepted) {
  const Transform T_model_room = MakePose(30.0, 0.0, 0.0, Eigen::Vector3d(1.0, -0.5, 0.2));
  const auto scene = SyntheticRoom(0.0, 4.5, true, Transform::Identity());
  const auto model = SyntheticRoom(0.0, 3.5, true, T_model_room);
  const AlignResult result = Make().Align(*scene, *model);
  ExpectPose(result, T_model_room.inverse(), 1.0, 0.1);
}

TEST(AlignerTest, CreateRefusesAnUnknownMethodAndABadParameter) {
  AlignerParams unknown;
  unknown.method = "x";
  const absl::StatusOr<Aligner> a = Aligner::Create(unknown);
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("unknown method 'x'"), std::string::npos) << a.status();
  AlignerParams levels;
  levels.yaw.icp.levels = 0;  // the table allows 1-10
  const absl::StatusOr<Aligner> b = Aligner::Create(levels);
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("yaw.icp.levels"), std::string::npos) << b.status();
  AlignerParams threads;
  threads.threads = 0;
  EXPECT_EQ(Aligner::Create(threads).status().code(), absl::StatusCode::kInvalidArgument);
  AlignerParams thesis;
  thesis.method = "thesis-sacia-icp";
  thesis.thesis.scores.min_inlier_fraction = 2.0;
  const absl::StatusOr<Aligner> c = Aligner::Create(thesis);
  EXPECT_NE(c.status().message().find("thesis.scores.min_inlier_fraction"), std::string::npos)
      << c.status();
  EXPECT_TRUE(Aligner::Create(AlignerParams{}).ok());
}

TEST(AlignerTest, ExhaustedBudgetGivesAReason) {
  AlignerParams params;
  params.time_budget_seconds = 0.0;
  const AlignResult result = Make(params).Align(*Pair().scene, *Pair().model);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kOutOfTime);
  EXPECT_NE(result.reason.find("time budget exhausted"), std::string::npos) << result.reason;
}

TEST(AlignerTest, MethodNamesStartWithDefault) {
  const std::vector<std::string> names = Aligner::MethodNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "default");
  EXPECT_NE(std::find(names.begin(), names.end(), "yaw-search"), names.end());
}

TEST(AlignerParamsTest, SetsKnownKeys) {
  AlignerParams params;
  EXPECT_TRUE(SetAlignerParam(params, "time_budget_seconds", 3.5).ok());
  EXPECT_DOUBLE_EQ(params.time_budget_seconds, 3.5);
  EXPECT_TRUE(SetAlignerParam(params, "yaw.search.yaw_step_deg", 1.0).ok());
  EXPECT_DOUBLE_EQ(params.yaw.search.yaw_step_deg, 1.0);
  EXPECT_TRUE(SetAlignerParam(params, "yaw.icp.max_iterations", std::string_view("20")).ok());
  EXPECT_EQ(params.yaw.icp.max_iterations, 20);
  EXPECT_TRUE(
      SetAlignerParam(params, "yaw.icp.final_full_resolution", std::string_view("false")).ok());
  EXPECT_FALSE(params.yaw.icp.final_full_resolution);
  EXPECT_TRUE(SetAlignerParam(params, "method", std::string_view("yaw-search")).ok());
  EXPECT_EQ(params.method, "yaw-search");
}

TEST(AlignerParamsTest, UnknownKeyAndOutOfRangeAreInvalidArguments) {
  AlignerParams params;
  const absl::Status unknown = SetAlignerParam(params, "yaw.no_such_key", 1.0);
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find("yaw.no_such_key"), std::string::npos);
  const absl::Status range = SetAlignerParam(params, "yaw.verify.max_conflict_ratio", 1.5);
  EXPECT_EQ(range.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(range.message().find("yaw.verify.max_conflict_ratio"), std::string::npos);
  EXPECT_DOUBLE_EQ(params.yaw.verify.max_conflict_ratio, VerifyParams{}.max_conflict_ratio);
  EXPECT_EQ(SetAlignerParam(params, "yaw.icp.levels", 2.5).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SetAlignerParam(params, "threads", std::string_view("two")).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SetAlignerParam(params, "method", std::string_view("nope")).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(AlignerParamsTest, KeysCoverEveryTable) {
  const std::vector<std::string> keys = AlignerParamKeys();
  for (const char* key : {"method", "time_budget_seconds", "threads", "yaw.search.yaw_step_deg",
                          "yaw.verify.margin", "yaw.level.max_tilt_deg"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  AlignerParams params;
  for (const auto& key : keys) {
    if (key.rfind("yaw.", 0) != 0) continue;
    // Every listed key is settable (to its own default value).
    const ParamTable table = YawSearchParamTable(params.yaw);
    const auto ref = std::find_if(table.begin(), table.end(),
                                  [&](const ParamRef& r) { return "yaw." + r.key == key; });
    ASSERT_NE(ref, table.end()) << key;
    double value = 0;
    if (auto* d = std::get_if<double*>(&ref->target)) value = **d;
    if (auto* i = std::get_if<int*>(&ref->target)) value = **i;
    if (auto* b = std::get_if<bool*>(&ref->target)) value = **b ? 1 : 0;
    EXPECT_TRUE(SetAlignerParam(params, key, value).ok()) << key;
  }
}

}  // namespace
}  // namespace atlas::alignment
