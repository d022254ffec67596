// End-to-end check of the scenario generator: runs atlas_bench_scenarios on the 2-scenario mini
// suite (small crops of geb079) and proves the written truth right: the model's occupied
// voxels, moved by T_scene_model, land on the scene's occupied voxels wherever the crops share
// space, and a truth off by a metre does not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "bench_octree_io.h"
#include "map_agreement.h"
#include "scenario.h"

namespace atlas::bench {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Fraction of the model's occupied voxels in the shared region (both crop boxes shrunk by one
// voxel, map frame) whose centre, moved by T_scene_model, is within one voxel (the 27
// neighbours) of an occupied scene voxel. `in_overlap` counts the voxels tested.
double HitFraction(const octomap::OcTree& scene, const octomap::OcTree& model,
                   const alignment::Transform& T_scene_model,
                   const alignment::Transform& T_map_model, const alignment::Box& shared,
                   size_t* in_overlap) {
  size_t tested = 0, hits = 0;
  for (const Eigen::Vector3d& q_model : OccupiedVoxelCentres(model)) {
    // Select by the true map position, so a wrong T_scene_model is tested on the same voxels.
    if (!shared.Contains(T_map_model * q_model)) continue;
    ++tested;
    hits += OccupiedNear(scene, T_scene_model * q_model);
  }
  *in_overlap = tested;
  return tested == 0 ? 0.0 : static_cast<double>(hits) / static_cast<double>(tested);
}

alignment::Box BoxFromJson(const json& j) {
  return alignment::Box::FromCorners(Eigen::Vector3d(j[0], j[1], j[2]),
                                     Eigen::Vector3d(j[3], j[4], j[5]));
}

TEST(BenchGenerator, WritesFilesAndATruthThatPutsTheModelOnTheScene) {
  const fs::path out =
      fs::temp_directory_path() / ("atlas_bench_generator_test_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string command =
      std::string(ATLAS_BENCH_SCENARIOS_EXE) + " --suite " + ATLAS_BENCH_MINI_SUITE + " --out " +
      out.string() + " --data-dir " + ATLAS_TEST_DATA_DIR + " > " +
      (fs::temp_directory_path() / "atlas_bench_generator_test.log").string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  auto suite_text = ReadTextFile(ATLAS_BENCH_MINI_SUITE);
  ASSERT_TRUE(suite_text.ok());
  auto suite = ParseSuite(*suite_text, ".");
  ASSERT_TRUE(suite.ok()) << suite.status();
  ASSERT_EQ(suite->scenarios.size(), 2u);

  for (const ScenarioSpec& spec : suite->scenarios) {
    SCOPED_TRACE(spec.name);
    const fs::path dir = out / spec.name;
    for (const char* file : {"scene.bt", "model.bt", "scene.ply", "model.ply", "truth.json"}) {
      EXPECT_TRUE(fs::exists(dir / file)) << file;
    }
    auto truth_text = ReadTextFile((dir / "truth.json").string());
    ASSERT_TRUE(truth_text.ok());
    const json truth = json::parse(*truth_text);
    auto T_scene_model = TransformFromJson(truth.at("T_scene_model"));
    ASSERT_TRUE(T_scene_model.ok()) << T_scene_model.status();
    // The truth is the inverse of the suite's move (p_model = T p_map).
    EXPECT_LT((T_scene_model->matrix() * spec.T_model_map().matrix() - Eigen::Matrix4d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
    EXPECT_TRUE(truth.at("overlapping").get<bool>());
    EXPECT_GT(truth.at("overlap").get<double>(), 0.05);
    EXPECT_LE(truth.at("overlap").get<double>(), 0.5);

    auto scene = ReadOctreeFile((dir / "scene.bt").string());
    auto model = ReadOctreeFile((dir / "model.bt").string());
    ASSERT_TRUE(scene.ok() && model.ok());
    EXPECT_DOUBLE_EQ((*scene)->getResolution(), 0.08);

    const double res = (*scene)->getResolution();
    alignment::Box shared;
    shared.min =
        BoxFromJson(truth.at("scene_box")).min.cwiseMax(BoxFromJson(truth.at("model_box")).min);
    shared.max =
        BoxFromJson(truth.at("scene_box")).max.cwiseMin(BoxFromJson(truth.at("model_box")).max);
    shared.min.array() += res;
    shared.max.array() -= res;
    ASSERT_TRUE(shared.IsValid());

    // The scene stays in the map frame, so T_map_model = T_scene_model.
    size_t tested = 0;
    const double right =
        HitFraction(**scene, **model, *T_scene_model, *T_scene_model, shared, &tested);
    EXPECT_GT(tested, 2000u);
    EXPECT_GE(right, 0.90) << "tested " << tested;

    // Control: the same voxels moved by a truth 1 m off along x mostly miss.
    alignment::Transform shifted = *T_scene_model;
    shifted.translation().x() += 1.0;
    size_t tested_shifted = 0;
    const double wrong =
        HitFraction(**scene, **model, shifted, *T_scene_model, shared, &tested_shifted);
    EXPECT_EQ(tested_shifted, tested);
    EXPECT_LT(wrong, right - 0.3);
  }

  fs::remove_all(out);
}

}  // namespace
}  // namespace atlas::bench
