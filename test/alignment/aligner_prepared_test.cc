// The server-facing facade: prepared maps, options (cancel, threads, prior), Refine(), the typed
// result (information, overlap, scores, reason codes) and the map signature.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <atomic>

#include "aligner_test_util.h"
#include "atlas/alignment/aligner.h"
#include "atlas/alignment/aligner_params.h"
#include "atlas/alignment/frames.h"

namespace atlas::alignment {
namespace {

using testing::Pair;
using testing::PreparedPair;
using testing::Unhurried;
using testing::UnhurriedAligner;

PreparedMap MustPrepare(const octomap::OcTree& tree, const Aligner& aligner = UnhurriedAligner()) {
  absl::StatusOr<PreparedMap> map = aligner.Prepare(tree);
  EXPECT_TRUE(map.ok()) << map.status();
  return *std::move(map);
}

const PreparedPair& Prepared() {
  static const PreparedPair* pair =
      new PreparedPair{MustPrepare(*Pair().scene), MustPrepare(*Pair().model)};
  return *pair;
}

void ExpectSymmetricPsdNonZero(const Eigen::Matrix<double, 6, 6>& information) {
  ASSERT_TRUE(information.allFinite());
  const double scale = information.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LT((information - information.transpose()).cwiseAbs().maxCoeff(), 1e-9 * scale);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(information);
  EXPECT_GT(eig.eigenvalues()(0), -1e-9 * scale) << eig.eigenvalues().transpose();
}

TEST(PreparedMapTest, DescribesItsMap) {
  const PreparedMap& scene = Prepared().scene;
  EXPECT_EQ(scene.method(), "default");
  EXPECT_DOUBLE_EQ(scene.resolution(), Pair().scene->getResolution());
  EXPECT_GT(scene.occupied_voxels(), 10000u);
  // At least the verification sample (12 bytes a voxel, up to 60000) and the grid.
  EXPECT_GT(scene.SizeBytes(), 12u * std::min<uint64_t>(scene.occupied_voxels(), 60000));
  EXPECT_LT(scene.SizeBytes(), 2000u * 1000 * 1000);
}

TEST(PreparedMapTest, EmptyTreeIsAnInvalidArgument) {
  octomap::OcTree empty(0.1);
  const absl::StatusOr<PreparedMap> map = UnhurriedAligner().Prepare(empty);
  EXPECT_EQ(map.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(PreparedAlignTest, PreparedOnceAlignedTwiceGivesIdenticalResults) {
  const AlignResult first = UnhurriedAligner().Align(Prepared().scene, Prepared().model);
  const AlignResult second = UnhurriedAligner().Align(Prepared().scene, Prepared().model);
  ASSERT_TRUE(first.success) << first.reason;
  EXPECT_LT(RotationErrorDeg(Transform(first.T_scene_model), Pair().truth), 1.0);
  EXPECT_LT(TranslationError(Transform(first.T_scene_model), Pair().truth), 0.16);
  EXPECT_EQ(first.T_scene_model, second.T_scene_model);
  EXPECT_EQ(first.information, second.information);
  EXPECT_EQ(first.scores, second.scores);
  // The offline overload prepares both maps itself, on two threads, the larger map's
  // verification grid on the other map's thread: the same pose, from the same grids.
  const AlignResult offline = UnhurriedAligner().Align(*Pair().scene, *Pair().model);
  ASSERT_TRUE(offline.success) << offline.reason;
  EXPECT_TRUE(Transform(offline.T_scene_model).isApprox(Transform(first.T_scene_model), 1e-9));
  for (const char* key : {"score", "agree_model_in_scene", "conflict_scene_in_model"}) {
    EXPECT_EQ(offline.scores.at(key), first.scores.at(key)) << key;
  }
}

// Cancelled before the preparation ends, the thread waiting for the larger map's grid is let go.
TEST(PreparedAlignTest, CancelledOfflineAlignReturnsCancelled) {
  CancelToken token;
  token.Cancel();
  AlignOptions options;
  options.cancel = &token;
  const AlignResult result = UnhurriedAligner().Align(*Pair().scene, *Pair().model, options);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kCancelled) << result.reason;
}

TEST(PreparedAlignTest, InformationIsSymmetricPositiveSemiDefiniteOnASuccess) {
  const AlignResult forward = UnhurriedAligner().Align(Prepared().scene, Prepared().model);
  ASSERT_TRUE(forward.success) << forward.reason;
  ExpectSymmetricPsdNonZero(forward.information);
  // Swapped inputs are answered through the inverse pose and its re-expressed information.
  const AlignResult backward = UnhurriedAligner().Align(Prepared().model, Prepared().scene);
  ASSERT_TRUE(backward.success) << backward.reason;
  ExpectSymmetricPsdNonZero(backward.information);
  EXPECT_NE(forward.scores.at("swapped"), backward.scores.at("swapped"));
  // The same correspondences either way: the information keeps its eigenvalues' total scale.
  const double forward_tt = forward.information.bottomRightCorner<3, 3>().trace();
  const double backward_tt = backward.information.bottomRightCorner<3, 3>().trace();
  EXPECT_NEAR(backward_tt, forward_tt, 1e-6 * forward_tt);
}

TEST(PreparedAlignTest, CancelledTokenGivesCancelled) {
  CancelToken token;
  token.Cancel();
  AlignOptions options;
  options.cancel = &token;
  const AlignResult result = UnhurriedAligner().Align(Prepared().scene, Prepared().model, options);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kCancelled) << result.reason;
  EXPECT_EQ(UnhurriedAligner().Prepare(*Pair().scene, options).status().code(),
            absl::StatusCode::kCancelled);
}

TEST(PreparedAlignTest, CancelDuringTheSearchStopsIt) {
  CancelToken token;
  AlignOptions options;
  options.cancel = &token;
  // Set from inside the run, as another thread would: the stages after it must notice.
  options.progress = [&token](std::string_view stage, double) {
    if (stage == "height") token.Cancel();
  };
  const AlignResult result = UnhurriedAligner().Align(Prepared().scene, Prepared().model, options);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kCancelled) << result.reason;
  for (const auto& [stage, seconds] : result.stage_seconds) EXPECT_NE(stage, "refine");
}

TEST(PreparedAlignTest, OptionsOverrideTheBudgetAndThreads) {
  AlignOptions options;
  options.time_budget_seconds = 1e-9;
  const AlignResult late = UnhurriedAligner().Align(Prepared().scene, Prepared().model, options);
  EXPECT_EQ(late.reason_code, AlignReason::kOutOfTime) << late.reason;
  AlignOptions one_thread;
  one_thread.threads = 1;
  const AlignResult serial =
      UnhurriedAligner().Align(Prepared().scene, Prepared().model, one_thread);
  ASSERT_TRUE(serial.success) << serial.reason;
  const AlignResult parallel = UnhurriedAligner().Align(Prepared().scene, Prepared().model);
  EXPECT_TRUE(Transform(serial.T_scene_model).isApprox(Transform(parallel.T_scene_model), 1e-9));
}

TEST(PreparedAlignTest, MapPreparedForAnotherPipelineIsInvalidInput) {
  AlignerParams thesis = Unhurried();
  thesis.method = "thesis-sacia-icp";
  const Aligner other = Aligner::Create(thesis).value();
  const AlignResult result = other.Align(Prepared().scene, Prepared().model);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.reason_code, AlignReason::kInvalidInput);
  EXPECT_NE(result.reason.find("prepared for method 'default'"), std::string::npos)
      << result.reason;
}

TEST(MapSignatureTest, SelfIsOneAndOtherBuildingsDiffer) {
  const MapSignature& scene = Prepared().scene.signature();
  const MapSignature& model = Prepared().model.signature();
  EXPECT_DOUBLE_EQ(SignatureSimilarity(scene, scene), 1.0);
  // Another part of the same building, turned by 150 degrees and tilted, is close...
  const double same_building = SignatureSimilarity(scene, model);
  // ... a lab of another building and an outdoor quad are less so.
  const PreparedMap lab = MustPrepare(*testing::LoadTree("fr_078_tidyup.bt"));
  const PreparedMap outdoor = MustPrepare(*testing::LoadTree("new_college.bt"));
  const double other_building = SignatureSimilarity(scene, lab.signature());
  const double outdoors = SignatureSimilarity(scene, outdoor.signature());
  RecordProperty("same_building", std::to_string(same_building));
  RecordProperty("other_building", std::to_string(other_building));
  RecordProperty("outdoors", std::to_string(outdoors));
  EXPECT_GT(same_building, other_building);
  EXPECT_GT(same_building, outdoors);
  EXPECT_LT(outdoors, 0.9);
  EXPECT_DOUBLE_EQ(SignatureSimilarity(scene, lab.signature()),
                   SignatureSimilarity(lab.signature(), scene));
}

}  // namespace
}  // namespace atlas::alignment
