// Aligner::Refine() and Align() with a prior on the thesis's own pair fr_079_t1 (5 cm, ground
// truth in test/data/SOURCES.md): a given pose is checked, not trusted.
#include <gtest/gtest.h>

#include "aligner_test_util.h"
#include "atlas/alignment/aligner.h"
#include "atlas/alignment/frames.h"
#include "prepared_map_data.h"

namespace atlas::alignment {
namespace {

using testing::Fr079T1Truth;
using testing::PreparedPair;
using testing::Unhurried;
using testing::UnhurriedAligner;

const PreparedPair& Fr079T1() {
  static const PreparedPair* pair = [] {
    const auto scene = testing::ReadOt("fr_079_t1/scene.ot");
    const auto model = testing::ReadOt("fr_079_t1/model.ot");
    return new PreparedPair{UnhurriedAligner().Prepare(*scene).value(),
                            UnhurriedAligner().Prepare(*model).value()};
  }();
  return *pair;
}

// The truth moved by a rotation about the model's centroid (not its frame origin) and a shift,
// in the scene frame.
Transform Perturbed(double yaw_deg, double roll_deg, const Eigen::Vector3d& shift) {
  const Transform truth = Fr079T1Truth();
  const Eigen::Vector3d pivot = truth * Fr079T1().model.data().centroid;
  Transform turn = Transform::Identity();
  turn.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(roll_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  turn.translation() = pivot - turn.linear() * pivot + shift;
  return turn * truth;
}

void ExpectNearTruth(const AlignResult& result, double max_rot_deg, double max_trans) {
  ASSERT_TRUE(result.success) << result.reason;
  EXPECT_EQ(result.reason_code, AlignReason::kNone);
  const Transform estimate(result.T_scene_model);
  EXPECT_LT(RotationErrorDeg(estimate, Fr079T1Truth()), max_rot_deg);
  EXPECT_LT(TranslationError(estimate, Fr079T1Truth()), max_trans);
}

TEST(RefineTest, RefinesAPerturbedTruth) {
  const Transform guess = Perturbed(3.0, 0.0, Eigen::Vector3d(0.2, -0.2, 0.1));
  ASSERT_GT(RotationErrorDeg(guess, Fr079T1Truth()), 2.9);
  const AlignResult result = UnhurriedAligner().Refine(Fr079T1().scene, Fr079T1().model, guess);
  ExpectNearTruth(result, 0.5, 0.05);
  EXPECT_GT(result.verification_score, 0.0);
  EXPECT_GT(result.overlap, 0.0);
  EXPECT_GT(result.information.trace(), 0.0);
  for (const auto& [stage, seconds] : result.stage_seconds) EXPECT_NE(stage, "yaw_search");
}

TEST(RefineTest, RefinesFromEitherSide) {
  const Transform guess = Perturbed(-2.0, 1.0, Eigen::Vector3d(-0.3, 0.1, 0.0));
  const AlignResult result =
      UnhurriedAligner().Refine(Fr079T1().model, Fr079T1().scene, guess.inverse());
  ASSERT_TRUE(result.success) << result.reason;
  const Transform estimate = Transform(result.T_scene_model).inverse();
  EXPECT_LT(RotationErrorDeg(estimate, Fr079T1Truth()), 0.5);
  EXPECT_LT(TranslationError(estimate, Fr079T1Truth()), 0.05);
}

// Building 079 repeats along its corridor (x): the truth shifted 16.5 m along it puts more model
// voxels on scene walls than the truth does, and many into scene free space. Refining from it
// must not end in a merge.
TEST(RefineTest, RefusesAGuessShiftedAlongTheCorridor) {
  const testing::GebPair& geb = testing::Pair();
  const PreparedMap scene = UnhurriedAligner().Prepare(*geb.scene).value();
  const PreparedMap model = UnhurriedAligner().Prepare(*geb.model).value();
  Transform shift = Transform::Identity();
  shift.translation() = Eigen::Vector3d(-16.5, 0, 0);
  const AlignResult wrong = UnhurriedAligner().Refine(scene, model, shift * geb.truth);
  EXPECT_FALSE(wrong.success);
  EXPECT_EQ(wrong.reason_code, AlignReason::kNoOverlap) << wrong.reason;
  EXPECT_NE(wrong.reason.find("occupancy verification"), std::string::npos) << wrong.reason;
  const AlignResult right = UnhurriedAligner().Refine(scene, model, geb.truth);
  ASSERT_TRUE(right.success) << right.reason;
  EXPECT_GT(wrong.scores.at("agree_model_in_scene"), right.scores.at("agree_model_in_scene"));
  // The thesis pair shifted 8 m: in free space of the scene, refused the same way.
  shift.translation() = Eigen::Vector3d(-8.0, 0, 0);
  const AlignResult off =
      UnhurriedAligner().Refine(Fr079T1().scene, Fr079T1().model, shift * Fr079T1Truth());
  EXPECT_FALSE(off.success);
  EXPECT_TRUE(off.reason_code == AlignReason::kNoOverlap ||
              off.reason_code == AlignReason::kRefinementDiverged)
      << AlignReasonName(off.reason_code) << ": " << off.reason;
}

TEST(RefineTest, RefusesAGuessWithoutOverlap) {
  const AlignResult result = UnhurriedAligner().Refine(
      Fr079T1().scene, Fr079T1().model, Perturbed(0.0, 0.0, Eigen::Vector3d(200, 0, 0)));
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kNoOverlap) << result.reason;
}

TEST(RefineTest, RefusesARefinementThatMovesTooFar) {
  AlignerParams strict = Unhurried();
  strict.yaw.refine.max_translation = 0.05;  // the guess is 0.3 m off: ICP must move farther
  const Aligner aligner = Aligner::Create(strict).value();
  const PreparedMap scene = aligner.Prepare(*testing::ReadOt("fr_079_t1/scene.ot")).value();
  const PreparedMap model = aligner.Prepare(*testing::ReadOt("fr_079_t1/model.ot")).value();
  const AlignResult result =
      aligner.Refine(scene, model, Perturbed(0.0, 0.0, Eigen::Vector3d(0.3, 0.0, 0.0)));
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kRefinementDiverged) << result.reason;
}

TEST(RefineTest, CancelledTokenGivesCancelled) {
  CancelToken token;
  token.Cancel();
  RunOptions options;
  options.cancel = &token;
  const AlignResult result =
      UnhurriedAligner().Refine(Fr079T1().scene, Fr079T1().model, Fr079T1Truth(), options);
  EXPECT_EQ(result.reason_code, AlignReason::kCancelled) << result.reason;
}

TEST(PriorTest, FindsThePoseFromAPriorNearTheTruth) {
  AlignOptions options;
  options.prior = PosePrior{Perturbed(8.0, 0.0, Eigen::Vector3d(1.0, -0.5, 0.0)), 2.0, 15.0};
  const AlignResult result = UnhurriedAligner().Align(Fr079T1().scene, Fr079T1().model, options);
  ExpectNearTruth(result, 0.5, 0.05);
  // The window is smaller than the circle: fewer yaw steps were searched.
  const AlignResult global = UnhurriedAligner().Align(Fr079T1().scene, Fr079T1().model);
  ASSERT_TRUE(global.success) << global.reason;
  EXPECT_LT(result.scores.at("yaw_steps"), global.scores.at("yaw_steps") / 4);
}

TEST(PriorTest, APriorAwayFromTheTruthFindsNothing) {
  AlignOptions options;
  options.prior = PosePrior{Perturbed(90.0, 0.0, Eigen::Vector3d(0, 0, 0)), 1.0, 10.0};
  const AlignResult result = UnhurriedAligner().Align(Fr079T1().scene, Fr079T1().model, options);
  EXPECT_FALSE(result.success);
  EXPECT_TRUE(result.reason_code == AlignReason::kNoOverlap ||
              result.reason_code == AlignReason::kNoHypothesis)
      << AlignReasonName(result.reason_code) << ": " << result.reason;
}

}  // namespace
}  // namespace atlas::alignment
