#include "bench_scoring.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench_octree_io.h"
#include "scenario.h"

namespace atlas::bench {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Fills the centroid and extent from the written maps (truth.json from an older generator).
absl::Status MeasureFromMaps(const fs::path& dir, ScenarioTruth& truth) {
  auto scene = ReadOctreeFile((dir / "scene.bt").string());
  if (!scene.ok()) return scene.status();
  auto model = ReadOctreeFile((dir / "model.bt").string());
  if (!model.ok()) return model.status();
  const PairGeometry geometry = MeasurePairGeometry(**scene, **model, truth.T_scene_model);
  truth.centroid_model = geometry.centroid_model;
  truth.extent_m = geometry.extent_m;
  return absl::OkStatus();
}

absl::StatusOr<ScenarioTruth> TruthFromJson(const json& j) {
  ScenarioTruth truth;
  auto T = TransformFromJson(j.at("T_scene_model"));
  if (!T.ok()) return absl::InvalidArgumentError("T_scene_model: " + T.status().ToString());
  truth.T_scene_model = *T;
  truth.map = j.value("map", std::string());
  truth.kind = j.value("kind", std::string());
  for (const auto& tag : j.value("tags", std::vector<std::string>())) {
    truth.tags += (truth.tags.empty() ? "" : ";") + tag;
  }
  truth.resolution = j.at("resolution").get<double>();
  truth.overlapping = j.value("overlapping", true);
  truth.overlap = j.value("overlap", 0.0);
  truth.noise_sigma = j.value("noise_sigma", 0.0);
  truth.dropout = j.value("dropout", 0.0);
  truth.yaw_deg = j.at("move").at("rpy_deg").at(2).get<double>();
  truth.occupied_voxels =
      j.value("scene_occupied", size_t{0}) + j.value("model_occupied", size_t{0});
  if (j.contains("model_centroid")) {
    for (int i = 0; i < 3; ++i)
      truth.centroid_model[i] = j.at("model_centroid").at(i).get<double>();
    truth.extent_m = j.value("extent_m", 0.0);
  }
  return truth;
}

Answer AnswerFromJson(const json& j) {
  Answer answer;
  answer.runner = j.value("runner", std::string("peer"));
  answer.param_set = j.value("param_set", std::string("default"));
  answer.method = j.value("method", std::string());
  answer.scenario = j.at("scenario").get<std::string>();
  answer.reported_match = j.at("reported_match").get<bool>();
  const json& T = j.at("T_est");
  if (!T.is_array() || T.size() != 16) throw std::invalid_argument("T_est: want 16 numbers");
  for (int i = 0; i < 16; ++i) answer.T_est(i / 4, i % 4) = T.at(i).get<double>();
  answer.time_s = j.at("time_s").get<double>();
  answer.cpu_s = j.value("cpu_s", 0.0);
  answer.stages = j.value("stages", std::string());
  answer.scores = j.value("scores", std::string());
  answer.reason = j.value("reason", std::string());
  answer.notes = j.value("notes", std::string());
  return answer;
}

}  // namespace

absl::StatusOr<ScenarioTruth> LoadScenarioTruth(const std::string& scenario_dir) {
  const fs::path dir(scenario_dir);
  auto text = ReadTextFile((dir / "truth.json").string());
  if (!text.ok()) return text.status();
  absl::StatusOr<ScenarioTruth> truth;
  try {
    truth = TruthFromJson(json::parse(*text));
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError((dir / "truth.json").string() + ": " + e.what());
  }
  if (!truth.ok()) {
    return absl::InvalidArgumentError((dir / "truth.json").string() + ": " +
                                      truth.status().ToString());
  }
  if (truth->extent_m <= 0.0) {
    if (absl::Status s = MeasureFromMaps(dir, *truth); !s.ok()) return s;
  }
  return truth;
}

ScoredRow Score(const Answer& answer, const ScenarioTruth& truth) {
  ScoredRow row;
  row.answer = answer;
  row.truth = truth;
  alignment::Transform T_est;
  T_est.matrix() = answer.T_est;
  row.errors = ComputePoseErrors(T_est, truth.T_scene_model, truth.centroid_model);
  row.verdict = Judge(truth.overlapping, answer.reported_match, row.errors, truth.resolution);
  row.translation_tolerance_m = TranslationTolerance(truth.resolution);
  return row;
}

absl::StatusOr<std::vector<Answer>> ParseAnswers(const std::string& json_lines) {
  std::vector<Answer> answers;
  std::istringstream in(json_lines);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      answers.push_back(AnswerFromJson(json::parse(line)));
    } catch (const std::exception& e) {  // json::exception or a malformed T_est
      return absl::InvalidArgumentError("answer line " + std::to_string(number) + ": " + e.what());
    }
  }
  return answers;
}

}  // namespace atlas::bench
