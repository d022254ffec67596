// atlas_bench_align: runs the Aligner over a generated scenario suite and scores every answer
// against its truth (thesis section 8.8.4: rotation and translation errors, T_err, success).
//
//   atlas_bench_align --scenarios DIR [--suite S.json] [--params SETS.json] [--method NAME]
//                     [--threads N] [--budget S] [--filter REGEX] [--out PREFIX]
//
// DIR holds <scenario>/{scene.bt, model.bt, truth.json} (atlas_bench_scenarios). --suite picks
// and orders the scenarios (default: every DIR/<name>/truth.json, by name). --params is a JSON
// object of named parameter sets, each {dotted key: value} applied with SetAlignerParam, e.g.
//   {"default": {}, "coarse": {"yaw.angle_step_deg": 2.0}}
// Parameters are applied as: library defaults, then --method/--threads/--budget, then the set.
// Every answer is scored by bench_scoring.h (the one success rule). Writes PREFIX.csv (one row
// per scenario and set), PREFIX.json (rows and summary) and PREFIX.summary.csv (bench_report.h;
// default prefix: ./ours), and prints a table and a summary.
// --list prints the method names and every parameter key.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/aligner_params.h"
#include "bench_cli.h"
#include "bench_octree_io.h"
#include "bench_report.h"
#include "bench_scoring.h"
#include "scenario.h"

namespace {

namespace fs = std::filesystem;
using atlas::alignment::AlignerParams;
using atlas::bench::Answer;
using atlas::bench::ScoredRow;
using ParamSets = std::vector<std::pair<std::string, AlignerParams>>;

absl::Status ApplyValue(AlignerParams& params, const std::string& key,
                        const nlohmann::ordered_json& value) {
  if (value.is_number()) return atlas::alignment::SetAlignerParam(params, key, value.get<double>());
  if (value.is_boolean())
    return atlas::alignment::SetAlignerParam(params, key, value.get<bool>() ? 1.0 : 0.0);
  if (value.is_string()) {
    return atlas::alignment::SetAlignerParam(params, key, value.get<std::string>());
  }
  return absl::InvalidArgumentError(key + ": value must be a number, bool or string");
}

// The named sets of a params file, each applied over `base`, in file order.
absl::StatusOr<ParamSets> LoadParamSets(const std::string& path, const AlignerParams& base) {
  auto text = atlas::bench::ReadTextFile(path);
  if (!text.ok()) return text.status();
  nlohmann::ordered_json j;  // keeps the sets in file order
  try {
    j = nlohmann::ordered_json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    return absl::InvalidArgumentError(path + ": " + e.what());
  }
  if (!j.is_object() || j.empty()) {
    return absl::InvalidArgumentError(path + ": want {\"set name\": {\"dotted.key\": value}, ...}");
  }
  ParamSets sets;
  for (const auto& [set_name, values] : j.items()) {
    AlignerParams params = base;
    if (!values.is_object()) {
      return absl::InvalidArgumentError(path + ": set " + set_name + " is not an object");
    }
    for (const auto& [key, value] : values.items()) {
      if (const absl::Status s = ApplyValue(params, key, value); !s.ok()) {
        return absl::InvalidArgumentError(path + ": set " + set_name + ": " + s.ToString());
      }
    }
    sets.emplace_back(set_name, params);
  }
  return sets;
}

// The suite's scenario names in order, or every generated scenario by name; then filtered.
absl::StatusOr<std::vector<std::string>> ScenarioNames(const std::string& scenarios_dir,
                                                       const std::string& suite_path,
                                                       const std::string& filter) {
  std::vector<std::string> names;
  if (!suite_path.empty()) {
    auto suite = atlas::bench::LoadSuite(suite_path);
    if (!suite.ok()) return suite.status();
    for (const auto& spec : suite->scenarios) names.push_back(spec.name);
  } else {
    for (const auto& entry : fs::directory_iterator(scenarios_dir)) {
      if (fs::exists(entry.path() / "truth.json"))
        names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
  }
  const std::regex pattern(filter);
  names.erase(std::remove_if(names.begin(), names.end(),
                             [&](const std::string& n) { return !std::regex_search(n, pattern); }),
              names.end());
  return names;
}

// Aligns one generated pair and returns what the aligner answered, timed.
absl::StatusOr<Answer> AlignPair(const atlas::alignment::Aligner& aligner, const fs::path& dir) {
  auto scene = atlas::bench::ReadOctreeFile((dir / "scene.bt").string());
  if (!scene.ok()) return scene.status();
  auto model = atlas::bench::ReadOctreeFile((dir / "model.bt").string());
  if (!model.ok()) return model.status();
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  atlas::alignment::AlignResult result;
  try {
    result = aligner.Align(**scene, **model);
  } catch (const std::exception& e) {
    result.success = false;
    result.reason = std::string("exception: ") + e.what();
  }
  Answer answer;
  answer.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  answer.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  answer.reported_match = result.success;
  answer.T_est = result.T_scene_model;
  answer.method = result.method;
  answer.reason = result.reason;
  answer.stages = atlas::bench::KeyValueText(result.stage_seconds, 4);
  answer.scores = atlas::bench::KeyValueText(
      std::vector<std::pair<std::string, double>>(result.scores.begin(), result.scores.end()), 6);
  answer.notes = "reported_match = AlignResult::success";
  return answer;
}

int ListMethodsAndKeys() {
  std::printf("methods:");
  for (const auto& name : atlas::alignment::Aligner::MethodNames()) {
    std::printf(" %s", name.c_str());
  }
  std::printf("\nparameter keys:\n");
  for (const auto& key : atlas::alignment::AlignerParamKeys()) std::printf("  %s\n", key.c_str());
  return 0;
}

// Runs every set over every scenario, printing each scored row as it comes.
absl::StatusOr<std::vector<ScoredRow>> RunSets(const ParamSets& sets,
                                               const std::vector<std::string>& names,
                                               const std::string& scenarios_dir) {
  std::vector<ScoredRow> rows;
  std::printf("%s\n", atlas::bench::TableHeader().c_str());
  for (const auto& [set_name, params] : sets) {
    absl::StatusOr<atlas::alignment::Aligner> aligner = atlas::alignment::Aligner::Create(params);
    if (!aligner.ok()) {
      return absl::InvalidArgumentError("set " + set_name + ": " + aligner.status().ToString());
    }
    for (const std::string& name : names) {
      const fs::path dir = fs::path(scenarios_dir) / name;
      auto truth = atlas::bench::LoadScenarioTruth(dir.string());
      if (!truth.ok()) {
        return absl::NotFoundError(name + ": " + truth.status().ToString() +
                                   " (generate the suite first)");
      }
      auto answer = AlignPair(*aligner, dir);
      if (!answer.ok()) return absl::NotFoundError(name + ": " + answer.status().ToString());
      answer->param_set = set_name;
      answer->scenario = name;
      if (answer->method.empty()) answer->method = params.method;
      rows.push_back(atlas::bench::Score(*answer, *truth));
      std::printf("%s\n", atlas::bench::TableLine(rows.back()).c_str());
      std::fflush(stdout);
    }
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenarios_dir, suite_path, params_path, method, filter = ".*", out_prefix = "ours";
  int threads = -1;
  double budget = -1.0;
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  bool list = false;
  CLI::App app("Runs the Aligner over a generated suite and scores every pair.",
               "atlas_bench_align");
  app.add_option("--scenarios", scenarios_dir, "generated scenario directory");
  app.add_option("--suite", suite_path, "suite JSON: picks and orders scenarios")
      ->check(CLI::ExistingFile);
  app.add_option("--params", params_path, "named parameter sets (JSON)")->check(CLI::ExistingFile);
  app.add_option("--method", method, "alignment method (see --list)");
  app.add_option("--threads", threads, "threads per alignment")->check(CLI::Range(1, 1024));
  app.add_option("--budget", budget, "time budget per pair, seconds")->check(CLI::PositiveNumber);
  app.add_option("--filter", filter, "regex on scenario names")->check(atlas::bench::RegexCheck());
  app.add_option("--out", out_prefix, "output prefix (PREFIX.csv, .json, .summary.csv)");
  app.add_flag("--list", list, "print the methods and parameter keys, then exit");
  if (const int rc = atlas::bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (list) return ListMethodsAndKeys();
  if (scenarios_dir.empty()) {
    std::cerr << "atlas_bench_align: --scenarios is required\n" << app.help();
    return 2;
  }
  auto names = ScenarioNames(scenarios_dir, suite_path, filter);
  if (!names.ok()) {
    std::cerr << names.status() << "\n";
    return 1;
  }

  // Parameters: library defaults, then --method/--threads/--budget, then each set's keys.
  AlignerParams base;
  if (!method.empty()) {
    if (const absl::Status s = atlas::alignment::SetAlignerParam(base, "method", method); !s.ok()) {
      std::cerr << "--method: " << s << "\n";
      return 2;
    }
  }
  if (threads > 0) base.threads = threads;
  if (budget > 0) base.time_budget_seconds = budget;
  absl::StatusOr<ParamSets> sets = ParamSets{{"default", base}};
  if (!params_path.empty()) sets = LoadParamSets(params_path, base);
  if (!sets.ok()) {
    std::cerr << sets.status() << "\n";
    return 1;
  }

  auto rows = RunSets(*sets, *names, scenarios_dir);
  if (!rows.ok()) {
    std::cerr << rows.status() << "\n";
    return 1;
  }
  std::printf("\n%s\n", atlas::bench::SummaryHeader().c_str());
  for (const std::string& set : atlas::bench::ParamSets(*rows)) {
    std::printf("%s\n", atlas::bench::SummaryLine(atlas::bench::Summarize(set, *rows)).c_str());
  }
  if (absl::Status s = atlas::bench::WriteReport(out_prefix, "ours", command, *rows); !s.ok()) {
    std::cerr << s << "\n";
    return 1;
  }
  std::printf("wrote %s.csv, %s.json and %s.summary.csv\n", out_prefix.c_str(), out_prefix.c_str(),
              out_prefix.c_str());
  return 0;
}
