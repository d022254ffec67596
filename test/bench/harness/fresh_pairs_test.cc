// Pairs of the fresh seeded suites that once went wrong, generated as the benchmark generates
// them (crop, move, noise, dropout from the suite's seed) and aligned by the default pipeline:
// whatever it answers, it never reports a match with a wrong pose.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "atlas/alignment/aligner.h"
#include "bench_metrics.h"
#include "bench_octree_io.h"
#include "scenario.h"

namespace atlas::bench {
namespace {

namespace fs = std::filesystem;

struct Generated {
  std::unique_ptr<octomap::OcTree> scene, model;
  alignment::Transform T_scene_model;
  Eigen::Vector3d centroid_model;
  double resolution = 0.0;
};

// Writes the named scenario of `suite_file` into a temporary folder and reads it back.
Generated Generate(const std::string& suite_file, const std::string& name) {
  absl::StatusOr<Suite> suite = LoadSuite(suite_file);
  EXPECT_TRUE(suite.ok()) << suite.status();
  Generated out;
  if (!suite.ok()) return out;
  const fs::path dir = fs::temp_directory_path() / ("atlas_fresh_pairs_" + name);
  for (const ScenarioSpec& spec : suite->scenarios) {
    if (spec.name != name) continue;
    nlohmann::json truth;
    const absl::Status written =
        GenerateScenario(spec, suite->name, suite->data_dir, dir.string(), false, &truth);
    EXPECT_TRUE(written.ok()) << written;
    auto scene = ReadOctreeFile((dir / "scene.bt").string());
    auto model = ReadOctreeFile((dir / "model.bt").string());
    auto T = TransformFromJson(truth["T_scene_model"]);
    EXPECT_TRUE(scene.ok() && model.ok() && T.ok());
    if (!scene.ok() || !model.ok() || !T.ok()) break;
    out.scene = std::move(*scene);
    out.model = std::move(*model);
    out.T_scene_model = *T;
    const auto& c = truth["model_centroid"];
    out.centroid_model =
        Eigen::Vector3d(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
    out.resolution = out.scene->getResolution();
  }
  fs::remove_all(dir);
  return out;
}

// fresh_20261229's campus_east_f overlaps on open ground: the wall search's best hypothesis was
// 31 deg and 98 m off and passed verification with 9 % of the model's voxels in the scene's free
// space. Refused or right, never that.
TEST(FreshPairsTest, CampusEastFIsNotMatchedWithAWrongPose) {
  const Generated pair =
      Generate(std::string(ATLAS_BENCH_SUITES_DIR) + "/fresh_20261229.json", "campus_east_f");
  ASSERT_TRUE(pair.scene && pair.model);
  absl::StatusOr<alignment::Aligner> aligner = alignment::Aligner::Create({});
  ASSERT_TRUE(aligner.ok()) << aligner.status();
  const alignment::AlignResult result = aligner->Align(*pair.scene, *pair.model);
  const PoseErrors errors = ComputePoseErrors(alignment::Transform(result.T_scene_model),
                                              pair.T_scene_model, pair.centroid_model);
  const Verdict verdict = Judge(true, result.success, errors, pair.resolution);
  EXPECT_FALSE(verdict.false_accept_wrong_pose)
      << errors.rotation_deg << " deg, " << errors.centroid_translation_m << " m";
  if (!result.success) EXPECT_FALSE(result.reason.empty());
}

}  // namespace
}  // namespace atlas::bench
