// End-to-end check of the scenario generator and the scoring tool: runs atlas_bench_scenarios on
// the 2-scenario mini suite (small crops of geb079) and proves the written truth right (the
// model's occupied voxels, moved by T_scene_model, land on the scene's occupied voxels wherever
// the crops share space, and a truth off by a metre does not; the recorded centroid is the
// model's), then scores hand-written answers with atlas_bench_score.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench_octree_io.h"
#include "bench_scoring.h"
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

// Generates the mini suite once for all tests of this file.
class BenchGenerator : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new fs::path(fs::temp_directory_path() /
                        ("atlas_bench_generator_test_" + std::to_string(::getpid())));
    fs::remove_all(*out_);
    const std::string command =
        std::string(ATLAS_BENCH_SCENARIOS_EXE) + " --suite " + ATLAS_BENCH_MINI_SUITE + " --out " +
        out_->string() + " --data-dir " + ATLAS_TEST_DATA_DIR + " > " +
        (fs::temp_directory_path() / "atlas_bench_generator_test.log").string();
    generated_ = std::system(command.c_str()) == 0;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*out_);
    delete out_;
  }
  void SetUp() override { ASSERT_TRUE(generated_) << "atlas_bench_scenarios failed"; }

  static fs::path* out_;
  static bool generated_;
};
fs::path* BenchGenerator::out_ = nullptr;
bool BenchGenerator::generated_ = false;

TEST_F(BenchGenerator, WritesFilesAndATruthThatPutsTheModelOnTheScene) {
  const fs::path out = *out_;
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
}

TEST_F(BenchGenerator, TruthRecordsTheModelCentroidAndThePairExtent) {
  const fs::path dir = *out_ / "geb079_mini_yaw30";
  auto model = ReadOctreeFile((dir / "model.bt").string());
  ASSERT_TRUE(model.ok()) << model.status();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> points = OccupiedVoxelCentres(**model);
  ASSERT_FALSE(points.empty());
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());

  auto truth = LoadScenarioTruth(dir.string());
  ASSERT_TRUE(truth.ok()) << truth.status();
  EXPECT_LT((truth->centroid_model - mean).norm(), 1e-6);
  // The boxes span x in [-2, 7] and y in [-4, 4]: the pair is at most 9 m across.
  EXPECT_GT(truth->extent_m, 8.0);
  EXPECT_LE(truth->extent_m, 9.0);
  EXPECT_GT(truth->occupied_voxels, points.size());

  // A truth.json written before the centroid was recorded gets it measured from the maps.
  const fs::path old_dir = *out_ / "old_truth";
  fs::create_directories(old_dir);
  for (const char* file : {"scene.bt", "model.bt"}) fs::copy_file(dir / file, old_dir / file);
  json old = json::parse(*ReadTextFile((dir / "truth.json").string()));
  old.erase("model_centroid");
  old.erase("extent_m");
  ASSERT_TRUE(WriteTextFile((old_dir / "truth.json").string(), old.dump()).ok());
  auto measured = LoadScenarioTruth(old_dir.string());
  ASSERT_TRUE(measured.ok()) << measured.status();
  EXPECT_LT((measured->centroid_model - truth->centroid_model).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(measured->extent_m, truth->extent_m);
}

// The rows of a result CSV by column name (the fields written here hold no commas).
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path) {
  std::istringstream in(*ReadTextFile(path.string()));
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) fields.push_back(cell);
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

json AnswerLine(const std::string& scenario, const std::string& param_set, bool reported,
                const alignment::Transform& T_est) {
  return {{"runner", "peer"},
          {"param_set", param_set},
          {"method", "hand"},
          {"scenario", scenario},
          {"reported_match", reported},
          {"time_s", 1.5},
          {"T_est", TransformToJson(T_est)}};
}

TEST_F(BenchGenerator, ScoreToolJudgesAnswersAtTheModelCentroid) {
  auto first = LoadScenarioTruth((*out_ / "geb079_mini_yaw30").string());
  auto second = LoadScenarioTruth((*out_ / "geb079_mini_yaw140_noisy").string());
  ASSERT_TRUE(first.ok() && second.ok());
  // Right answer; the truth turned 2 deg about the model centroid (a wrong pose); no answer.
  alignment::Transform turned = second->T_scene_model;
  turned.translate(second->centroid_model);
  turned.rotate(Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  turned.translate(-second->centroid_model);
  const std::string answers =
      AnswerLine("geb079_mini_yaw30", "a", true, first->T_scene_model).dump() + "\n" +
      AnswerLine("geb079_mini_yaw140_noisy", "a", true, turned).dump() + "\n" +
      AnswerLine("geb079_mini_yaw30", "b", false, first->T_scene_model).dump() + "\n";
  const fs::path answers_path = *out_ / "answers.jsonl";
  ASSERT_TRUE(WriteTextFile(answers_path.string(), answers).ok());
  const fs::path prefix = *out_ / "scored";
  const std::string command = std::string(ATLAS_BENCH_SCORE_EXE) + " --scenarios " +
                              out_->string() + " --answers " + answers_path.string() + " --out " +
                              prefix.string() + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  const auto rows = ReadCsv(prefix.string() + ".csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("runner"), "peer");
  EXPECT_EQ(rows[0].at("success"), "1");
  EXPECT_LT(std::stod(rows[0].at("centroid_err_m")), 1e-6);
  EXPECT_EQ(rows[1].at("success"), "0");
  EXPECT_EQ(rows[1].at("false_accept_wrong_pose"), "1");
  EXPECT_NEAR(std::stod(rows[1].at("rot_err_deg")), 2.0, 1e-4);
  EXPECT_LT(std::stod(rows[1].at("centroid_err_m")), 1e-6);  // turned about it
  EXPECT_EQ(rows[2].at("success"), "0");
  EXPECT_EQ(rows[2].at("pose_ok"), "1");  // right pose, but no match reported
  EXPECT_DOUBLE_EQ(std::stod(rows[2].at("trans_tol_m")), 0.16);
  const auto summary = ReadCsv(prefix.string() + ".summary.csv");
  ASSERT_EQ(summary.size(), 2u);  // sets a and b
  EXPECT_EQ(summary[0].at("successes"), "1");

  // An answer for a scenario that was never generated is an error, not a row.
  ASSERT_TRUE(
      WriteTextFile(answers_path.string(), AnswerLine("missing", "a", true, turned).dump() + "\n")
          .ok());
  EXPECT_NE(std::system(command.c_str()), 0);
}

}  // namespace
}  // namespace atlas::bench
