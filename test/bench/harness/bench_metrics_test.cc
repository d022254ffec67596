// The harness's metric functions against hand-computed values.
#include "bench_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scenario.h"

namespace atlas::bench {
namespace {

using alignment::Transform;

Transform Pose(double x, double y, double z, double roll, double pitch, double yaw) {
  return TransformFromXyzRpy(Eigen::Vector3d(x, y, z), Eigen::Vector3d(roll, pitch, yaw));
}

// Errors of a model whose centroid is its frame's origin (both translation errors agree).
PoseErrors Errors(const Transform& estimate, const Transform& truth) {
  return ComputePoseErrors(estimate, truth, Eigen::Vector3d::Zero());
}

// `angle_deg` about the vertical through `centre_model`, in the model frame.
Transform RotationAbout(const Eigen::Vector3d& centre_model, double angle_deg) {
  Transform T = Transform::Identity();
  T.translate(centre_model);
  T.rotate(Eigen::AngleAxisd(angle_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  T.translate(-centre_model);
  return T;
}

TEST(BenchMetrics, RotationErrorIsTheRelativeAngle) {
  EXPECT_NEAR(Errors(Pose(0, 0, 0, 0, 0, 30), Pose(0, 0, 0, 0, 0, 20)).rotation_deg, 10.0, 1e-9);
  EXPECT_NEAR(Errors(Pose(0, 0, 0, 90, 0, 0), Pose(0, 0, 0, 0, 0, 0)).rotation_deg, 90.0, 1e-9);
  // Yaw 170 vs -170 is 20 degrees apart, not 340.
  EXPECT_NEAR(Errors(Pose(0, 0, 0, 0, 0, 170), Pose(0, 0, 0, 0, 0, -170)).rotation_deg, 20.0, 1e-9);
}

TEST(BenchMetrics, TranslationErrorIsTheDistanceOfTranslations) {
  const PoseErrors errors = Errors(Pose(1, 2, 3, 0, 0, 5), Pose(1, 5, 7, 0, 0, 5));
  EXPECT_NEAR(errors.translation_m, 5.0, 1e-12);  // (0, 3, 4)
  EXPECT_NEAR(errors.rotation_deg, 0.0, 1e-6);
}

TEST(BenchMetrics, ThesisTErrByHand) {
  // Same rotation: T_est inv(T_true) = [I | t_est - t_true], so T_err = |t_est - t_true|.
  EXPECT_NEAR(Errors(Pose(1, 2, 3, 0, 0, 40), Pose(1, 5, 7, 0, 0, 40)).t_err, 5.0, 1e-9);
  // Pure 90 deg yaw error at the origin: ||Rz(90) - I||_F = 2 sqrt(2) sin(45 deg) = 2.
  EXPECT_NEAR(Errors(Pose(0, 0, 0, 0, 0, 90), Pose(0, 0, 0, 0, 0, 0)).t_err, 2.0, 1e-9);
  // 1 deg yaw error with t = (10, 0, 0) in both: rotation block 2 sqrt(2) sin(0.5 deg) =
  // 0.0246826, translation block 10 * 2 sin(0.5 deg) = 0.1745307; T_err = 0.1762675.
  EXPECT_NEAR(Errors(Pose(10, 0, 0, 0, 0, 1), Pose(10, 0, 0, 0, 0, 0)).t_err, 0.1762675, 1e-6);
}

TEST(BenchMetrics, ARotationAboutTheCentroidMovesOnlyTheOrigin) {
  // A campus-like model: its data 215 m from its origin. The estimate is the truth turned by
  // 0.15 deg about the data's centroid, so the merged voxels stay put.
  const Eigen::Vector3d centroid(215, 0, 2);
  const Transform truth = Pose(3, -4, 0.5, 1, 2, 120);
  const Transform estimate = truth * RotationAbout(centroid, 0.15);
  const PoseErrors errors = ComputePoseErrors(estimate, truth, centroid);
  EXPECT_NEAR(errors.rotation_deg, 0.15, 1e-9);
  EXPECT_NEAR(errors.centroid_translation_m, 0.0, 1e-9);
  // 215 m x 2 sin(0.075 deg) of lever arm at the origin.
  EXPECT_NEAR(errors.translation_m, 215.0 * 2 * std::sin(0.075 * M_PI / 180.0), 1e-6);
  EXPECT_GT(errors.translation_m, 0.5);
  // Judged at the centroid it is right, though the origin is 0.56 m off (tolerance 0.4 m).
  EXPECT_TRUE(PoseWithinTolerance(errors, 0.2));
}

TEST(BenchMetrics, ARotationAboutTheOriginIsJudgedWhereTheDataIs) {
  // The same 0.15 deg about the model origin: the origin stays, the data 215 m away moves.
  const Eigen::Vector3d centroid(215, 0, 2);
  const Transform truth = Pose(3, -4, 0.5, 1, 2, 120);
  const PoseErrors errors =
      ComputePoseErrors(truth * RotationAbout(Eigen::Vector3d::Zero(), 0.15), truth, centroid);
  EXPECT_NEAR(errors.translation_m, 0.0, 1e-9);
  EXPECT_NEAR(errors.centroid_translation_m,
              std::hypot(215.0, 0.0) * 2 * std::sin(0.075 * M_PI / 180.0), 1e-6);
  EXPECT_FALSE(PoseWithinTolerance(errors, 0.2));
}

TEST(BenchMetrics, APureShiftIsTheSameErrorEverywhere) {
  const Transform truth = Pose(10, 20, 1, 0, 3, 45);
  Transform estimate = truth;
  estimate.pretranslate(Eigen::Vector3d(0.3, -0.4, 0));  // 0.5 m in the scene frame
  const PoseErrors errors = ComputePoseErrors(estimate, truth, Eigen::Vector3d(-50, 80, 3));
  EXPECT_NEAR(errors.translation_m, 0.5, 1e-9);
  EXPECT_NEAR(errors.centroid_translation_m, 0.5, 1e-9);
  EXPECT_NEAR(TranslationErrorAt(estimate, truth, Eigen::Vector3d(7, 7, 7)), 0.5, 1e-9);
}

TEST(BenchMetrics, TranslationToleranceIsTwoVoxelsButAtLeastTenCentimetres) {
  EXPECT_DOUBLE_EQ(TranslationTolerance(0.02), 0.1);
  EXPECT_DOUBLE_EQ(TranslationTolerance(0.05), 0.1);
  EXPECT_DOUBLE_EQ(TranslationTolerance(0.08), 0.16);
  EXPECT_DOUBLE_EQ(TranslationTolerance(0.2), 0.4);
}

TEST(BenchMetrics, SuccessRule) {
  PoseErrors errors;
  errors.rotation_deg = 0.9;
  errors.centroid_translation_m = 0.09;
  errors.translation_m = 5.0;  // the origin error does not count
  EXPECT_TRUE(PoseWithinTolerance(errors, 0.05));
  errors.rotation_deg = 1.1;
  EXPECT_FALSE(PoseWithinTolerance(errors, 0.05));
  errors.rotation_deg = 1.0;
  errors.centroid_translation_m = 0.11;
  EXPECT_FALSE(PoseWithinTolerance(errors, 0.05));  // tolerance 0.1 m at 5 cm
  EXPECT_TRUE(PoseWithinTolerance(errors, 0.08));   // tolerance 0.16 m at 8 cm
  errors.centroid_translation_m = std::nan("");
  EXPECT_FALSE(PoseWithinTolerance(errors, 0.2));
}

TEST(BenchMetrics, JudgeNamesBothKindsOfFalseAccept) {
  PoseErrors right;
  right.rotation_deg = 0.2;
  right.centroid_translation_m = 0.03;
  PoseErrors wrong;
  wrong.rotation_deg = 0.5;
  wrong.centroid_translation_m = 16.5;  // the corridor repeat

  const Verdict ok = Judge(true, true, right, 0.05);
  EXPECT_TRUE(ok.success);
  EXPECT_FALSE(ok.false_accept_wrong_pose);

  const Verdict wrong_pose = Judge(true, true, wrong, 0.05);
  EXPECT_FALSE(wrong_pose.success);
  EXPECT_TRUE(wrong_pose.false_accept_wrong_pose);
  EXPECT_FALSE(wrong_pose.false_accept_nomatch);

  const Verdict missed = Judge(true, false, right, 0.05);
  EXPECT_FALSE(missed.success);
  EXPECT_TRUE(missed.pose_ok);
  EXPECT_FALSE(missed.false_accept_wrong_pose);

  const Verdict no_match_accepted = Judge(false, true, right, 0.05);
  EXPECT_TRUE(no_match_accepted.false_accept_nomatch);
  EXPECT_FALSE(no_match_accepted.success);
  EXPECT_FALSE(no_match_accepted.correct_reject);

  const Verdict rejected = Judge(false, false, wrong, 0.05);
  EXPECT_TRUE(rejected.correct_reject);
  EXPECT_FALSE(rejected.false_accept_nomatch);
}

TEST(BenchMetrics, PercentileInterpolatesLinearly) {
  EXPECT_DOUBLE_EQ(Percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_NEAR(Percentile({4, 1, 3, 2}, 90), 3.7, 1e-12);
  EXPECT_DOUBLE_EQ(Percentile({7}, 90), 7.0);
  EXPECT_DOUBLE_EQ(Percentile({}, 50), 0.0);
}

TEST(BenchMetrics, MoveConventionMatchesTheThesisPair) {
  // SOURCES.md: T for fr_079_t1 = Rx(5) Ry(5) Rz(60), t = (12, 6, 0.5).
  const Eigen::Matrix4d T = Pose(12, 6, 0.5, 5, 5, 60).matrix();
  Eigen::Matrix4d expected;
  expected << 0.498097, -0.862730, 0.087156, 12.0,  //
      0.866528, 0.491519, -0.086824, 6.0,           //
      0.032067, 0.118770, 0.992404, 0.5,            //
      0, 0, 0, 1;
  EXPECT_LT((T - expected).cwiseAbs().maxCoeff(), 2e-6);
}

}  // namespace
}  // namespace atlas::bench
