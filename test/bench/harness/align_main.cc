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
// Writes PREFIX.csv (one row per scenario and set), PREFIX.json (rows and summary) and
// PREFIX.summary.csv (default prefix: ./ours), and prints a table and a summary.
// --list prints the method names and every parameter key.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/aligner_params.h"
#include "bench_cli.h"
#include "bench_metrics.h"
#include "bench_octree_io.h"
#include "scenario.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using atlas::alignment::AlignerParams;

// One row of the results; the same columns as test/bench/peer/open3d_peer.py writes.
struct Row {
  std::string param_set, method, scenario, map, kind, tags, reason, stages, scores, notes;
  double resolution = 0, overlap = 0, noise_sigma = 0, dropout = 0, yaw_deg = 0;
  bool overlapping = true, reported_match = false;
  atlas::bench::PoseErrors errors;
  atlas::bench::Verdict verdict;
  double time_s = 0;  // wall clock
  double cpu_s = 0;   // process CPU time, all threads (the machine may be shared)
  Eigen::Matrix4d T_est = Eigen::Matrix4d::Identity();
};

const char* kCsvHeader =
    "runner,param_set,method,scenario,map,kind,tags,resolution,overlapping,overlap,noise_sigma,"
    "dropout,yaw_deg,reported_match,pose_ok,success,false_accept_nomatch,"
    "false_accept_wrong_pose,rot_err_deg,trans_err_m,t_err,time_s,cpu_s,stages,scores,reason,T_est,"
    "notes";

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c == '\n' ? ' ' : c;
  }
  return quoted + "\"";
}

std::string Number(double value, int precision = 6) {
  if (!std::isfinite(value)) return "nan";
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

std::string MatrixText(const Eigen::Matrix4d& m) {
  std::string text;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) text += (text.empty() ? "" : " ") + Number(m(r, c), 9);
  }
  return text;
}

struct Summary {
  std::string param_set;
  int scenarios = 0, overlapping = 0, successes = 0, pose_ok = 0, non_overlapping = 0;
  int correct_rejects = 0, false_accept_nomatch = 0, false_accept_wrong_pose = 0;
  double success_rate = 0, median_time = 0, p90_time = 0, total_time = 0;
  double median_rot_err_success = 0, median_trans_err_success = 0;
};

Summary Summarize(const std::string& set, const std::vector<Row>& rows) {
  Summary s;
  s.param_set = set;
  std::vector<double> times, rot, trans;
  for (const Row& row : rows) {
    if (row.param_set != set) continue;
    ++s.scenarios;
    times.push_back(row.time_s);
    s.total_time += row.time_s;
    if (row.overlapping) {
      ++s.overlapping;
      s.successes += row.verdict.success;
      s.pose_ok += row.verdict.pose_ok;
      s.false_accept_wrong_pose += row.verdict.false_accept_wrong_pose;
      if (row.verdict.success) {
        rot.push_back(row.errors.rotation_deg);
        trans.push_back(row.errors.translation_m);
      }
    } else {
      ++s.non_overlapping;
      s.correct_rejects += row.verdict.correct_reject;
      s.false_accept_nomatch += row.verdict.false_accept_nomatch;
    }
  }
  s.success_rate = s.overlapping == 0 ? 0.0 : static_cast<double>(s.successes) / s.overlapping;
  s.median_time = atlas::bench::Percentile(times, 50);
  s.p90_time = atlas::bench::Percentile(times, 90);
  s.median_rot_err_success = atlas::bench::Percentile(rot, 50);
  s.median_trans_err_success = atlas::bench::Percentile(trans, 50);
  return s;
}

json SummaryJson(const Summary& s) {
  return {{"param_set", s.param_set},
          {"scenarios", s.scenarios},
          {"overlapping", s.overlapping},
          {"successes", s.successes},
          {"success_rate", s.success_rate},
          {"pose_ok", s.pose_ok},
          {"non_overlapping", s.non_overlapping},
          {"correct_rejects", s.correct_rejects},
          {"false_accept_nomatch", s.false_accept_nomatch},
          {"false_accept_wrong_pose", s.false_accept_wrong_pose},
          {"median_time_s", s.median_time},
          {"p90_time_s", s.p90_time},
          {"total_time_s", s.total_time},
          {"median_rot_err_deg_success", s.median_rot_err_success},
          {"median_trans_err_m_success", s.median_trans_err_success}};
}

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
  if (list) {
    std::printf("methods:");
    for (const auto& name : atlas::alignment::Aligner::MethodNames()) {
      std::printf(" %s", name.c_str());
    }
    std::printf("\nparameter keys:\n");
    for (const auto& key : atlas::alignment::AlignerParamKeys()) {
      std::printf("  %s\n", key.c_str());
    }
    return 0;
  }
  if (scenarios_dir.empty()) {
    std::cerr << "atlas_bench_align: --scenarios is required\n" << app.help();
    return 2;
  }

  // Scenario names: the suite's order, or every generated scenario by name.
  std::vector<std::string> names;
  if (!suite_path.empty()) {
    auto suite = atlas::bench::LoadSuite(suite_path);
    if (!suite.ok()) {
      std::cerr << suite.status() << "\n";
      return 1;
    }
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

  // Parameter sets.
  AlignerParams base;
  if (!method.empty()) {
    if (const absl::Status s = atlas::alignment::SetAlignerParam(base, "method", method); !s.ok()) {
      std::cerr << "--method: " << s << "\n";
      return 2;
    }
  }
  if (threads > 0) base.threads = threads;
  if (budget > 0) base.time_budget_seconds = budget;
  std::vector<std::pair<std::string, AlignerParams>> sets;
  if (params_path.empty()) {
    sets.emplace_back("default", base);
  } else {
    auto text = atlas::bench::ReadTextFile(params_path);
    if (!text.ok()) {
      std::cerr << text.status() << "\n";
      return 1;
    }
    nlohmann::ordered_json j;  // keeps the sets in file order
    try {
      j = nlohmann::ordered_json::parse(*text);
    } catch (const json::exception& e) {
      std::cerr << params_path << ": " << e.what() << "\n";
      return 1;
    }
    if (!j.is_object() || j.empty()) {
      std::cerr << params_path << ": want {\"set name\": {\"dotted.key\": value}, ...}\n";
      return 1;
    }
    for (const auto& [set_name, values] : j.items()) {
      AlignerParams params = base;
      if (!values.is_object()) {
        std::cerr << params_path << ": set " << set_name << " is not an object\n";
        return 1;
      }
      for (const auto& [key, value] : values.items()) {
        if (const absl::Status s = ApplyValue(params, key, value); !s.ok()) {
          std::cerr << params_path << ": set " << set_name << ": " << s << "\n";
          return 1;
        }
      }
      sets.emplace_back(set_name, params);
    }
  }

  std::vector<Row> rows;
  std::printf("%-12s %-34s %5s %6s %5s %8s %8s %7s %7s %s\n", "set", "scenario", "r", "match", "ok",
              "rot_deg", "trans_m", "T_err", "time_s", "verdict / reason");
  for (const auto& [set_name, params] : sets) {
    absl::StatusOr<atlas::alignment::Aligner> created = atlas::alignment::Aligner::Create(params);
    if (!created.ok()) {
      std::cerr << "set " << set_name << ": " << created.status() << "\n";
      return 1;
    }
    const atlas::alignment::Aligner& aligner = *created;
    for (const std::string& name : names) {
      const fs::path dir = fs::path(scenarios_dir) / name;
      Row row;
      row.param_set = set_name;
      row.method = params.method;
      row.scenario = name;
      auto truth_text = atlas::bench::ReadTextFile((dir / "truth.json").string());
      if (!truth_text.ok()) {
        std::cerr << name << ": " << truth_text.status() << " (generate the suite first)\n";
        return 1;
      }
      const json truth = json::parse(*truth_text);
      auto T_true = atlas::bench::TransformFromJson(truth.at("T_scene_model"));
      if (!T_true.ok()) {
        std::cerr << name << ": truth " << T_true.status() << "\n";
        return 1;
      }
      row.map = truth.value("map", std::string());
      row.kind = truth.value("kind", std::string());
      for (const auto& tag : truth.value("tags", std::vector<std::string>())) {
        row.tags += (row.tags.empty() ? "" : ";") + tag;
      }
      row.resolution = truth.value("resolution", 0.0);
      row.overlapping = truth.value("overlapping", true);
      row.overlap = truth.value("overlap", 0.0);
      row.noise_sigma = truth.value("noise_sigma", 0.0);
      row.dropout = truth.value("dropout", 0.0);
      row.yaw_deg = truth.at("move").at("rpy_deg").at(2).get<double>();
      auto scene = atlas::bench::ReadOctreeFile((dir / "scene.bt").string());
      auto model = atlas::bench::ReadOctreeFile((dir / "model.bt").string());
      if (!scene.ok() || !model.ok()) {
        std::cerr << name << ": " << (scene.ok() ? model.status() : scene.status()) << "\n";
        return 1;
      }
      const auto start = std::chrono::steady_clock::now();
      const std::clock_t cpu_start = std::clock();
      atlas::alignment::AlignResult result;
      try {
        result = aligner.Align(**scene, **model);
      } catch (const std::exception& e) {
        result.success = false;
        result.reason = std::string("exception: ") + e.what();
      }
      row.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      row.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
      row.reported_match = result.success;
      row.T_est = result.T_scene_model;
      if (!result.method.empty()) row.method = result.method;
      row.reason = result.reason;
      for (const auto& [stage, seconds] : result.stage_seconds) {
        row.stages += (row.stages.empty() ? "" : ";") + stage + "=" + Number(seconds, 4);
      }
      for (const auto& [score, value] : result.scores) {
        row.scores += (row.scores.empty() ? "" : ";") + score + "=" + Number(value, 5);
      }
      atlas::alignment::Transform T_est;
      T_est.matrix() = result.T_scene_model;
      row.errors = atlas::bench::ComputePoseErrors(T_est, *T_true);
      row.verdict =
          atlas::bench::Judge(row.overlapping, row.reported_match, row.errors, row.resolution);
      row.notes = "reported_match = AlignResult::success";
      const char* verdict = row.verdict.success                   ? "success"
                            : row.verdict.correct_reject          ? "correct reject"
                            : row.verdict.false_accept_nomatch    ? "FALSE ACCEPT (no-match pair)"
                            : row.verdict.false_accept_wrong_pose ? "FALSE ACCEPT (wrong pose)"
                                                                  : "missed";
      std::printf("%-12s %-34s %5.3f %6s %5s %8.3f %8.3f %7.3f %7.2f %s%s%s\n", set_name.c_str(),
                  name.c_str(), row.overlap, row.reported_match ? "yes" : "no",
                  row.verdict.pose_ok ? "yes" : "no", row.errors.rotation_deg,
                  row.errors.translation_m, row.errors.t_err, row.time_s, verdict,
                  row.reason.empty() ? "" : " / ", row.reason.c_str());
      std::fflush(stdout);
      rows.push_back(std::move(row));
    }
  }

  // Summary table.
  std::vector<Summary> summaries;
  for (const auto& [set_name, params] : sets) summaries.push_back(Summarize(set_name, rows));
  std::printf("\n%-12s %9s %9s %7s %9s %9s %9s %8s %8s\n", "set", "success", "rate", "pose_ok",
              "fa_nomat", "fa_wrong", "rejects", "med_s", "p90_s");
  for (const Summary& s : summaries) {
    std::printf("%-12s %5d/%-3d %9.3f %7d %5d/%-3d %9d %5d/%-3d %8.2f %8.2f\n", s.param_set.c_str(),
                s.successes, s.overlapping, s.success_rate, s.pose_ok, s.false_accept_nomatch,
                s.non_overlapping, s.false_accept_wrong_pose, s.correct_rejects, s.non_overlapping,
                s.median_time, s.p90_time);
  }

  // Files.
  std::ofstream csv(out_prefix + ".csv");
  csv << kCsvHeader << "\n";
  for (const Row& r : rows) {
    csv << "ours," << CsvField(r.param_set) << "," << CsvField(r.method) << ","
        << CsvField(r.scenario) << "," << CsvField(r.map) << "," << r.kind << ","
        << CsvField(r.tags) << "," << Number(r.resolution) << "," << (r.overlapping ? 1 : 0) << ","
        << Number(r.overlap) << "," << Number(r.noise_sigma) << "," << Number(r.dropout) << ","
        << Number(r.yaw_deg) << "," << (r.reported_match ? 1 : 0) << ","
        << (r.verdict.pose_ok ? 1 : 0) << "," << (r.verdict.success ? 1 : 0) << ","
        << (r.verdict.false_accept_nomatch ? 1 : 0) << ","
        << (r.verdict.false_accept_wrong_pose ? 1 : 0) << "," << Number(r.errors.rotation_deg)
        << "," << Number(r.errors.translation_m) << "," << Number(r.errors.t_err) << ","
        << Number(r.time_s) << "," << Number(r.cpu_s) << "," << CsvField(r.stages) << ","
        << CsvField(r.scores) << "," << CsvField(r.reason) << "," << MatrixText(r.T_est) << ","
        << CsvField(r.notes) << "\n";
  }
  csv.close();
  json out;
  out["runner"] = "ours";
  out["command"] = command;
  out["notes"] =
      "success: overlapping pair, reported match, rotation error <= 1 deg and translation error "
      "<= max(0.1 m, 2 x resolution); false_accept_nomatch: match reported on a non-overlapping "
      "pair; false_accept_wrong_pose: match reported with a pose outside the tolerance";
  out["summary"] = json::array();
  for (const Summary& s : summaries) out["summary"].push_back(SummaryJson(s));
  out["rows"] = json::array();
  for (const Row& r : rows) {
    out["rows"].push_back({{"param_set", r.param_set},
                           {"method", r.method},
                           {"scenario", r.scenario},
                           {"map", r.map},
                           {"overlapping", r.overlapping},
                           {"overlap", r.overlap},
                           {"reported_match", r.reported_match},
                           {"pose_ok", r.verdict.pose_ok},
                           {"success", r.verdict.success},
                           {"false_accept_nomatch", r.verdict.false_accept_nomatch},
                           {"false_accept_wrong_pose", r.verdict.false_accept_wrong_pose},
                           {"rot_err_deg", r.errors.rotation_deg},
                           {"trans_err_m", r.errors.translation_m},
                           {"t_err", r.errors.t_err},
                           {"time_s", r.time_s},
                           {"cpu_s", r.cpu_s},
                           {"stages", r.stages},
                           {"scores", r.scores},
                           {"reason", r.reason},
                           {"T_est", MatrixText(r.T_est)}});
  }
  std::ofstream(out_prefix + ".json") << out.dump(2) << "\n";
  std::ofstream summary_csv(out_prefix + ".summary.csv");
  summary_csv << "runner,param_set,scenarios,overlapping,successes,success_rate,pose_ok,"
                 "non_overlapping,correct_rejects,false_accept_nomatch,false_accept_wrong_pose,"
                 "median_time_s,p90_time_s,total_time_s\n";
  for (const Summary& s : summaries) {
    summary_csv << "ours," << CsvField(s.param_set) << "," << s.scenarios << "," << s.overlapping
                << "," << s.successes << "," << Number(s.success_rate) << "," << s.pose_ok << ","
                << s.non_overlapping << "," << s.correct_rejects << "," << s.false_accept_nomatch
                << "," << s.false_accept_wrong_pose << "," << Number(s.median_time) << ","
                << Number(s.p90_time) << "," << Number(s.total_time) << "\n";
  }
  std::printf("wrote %s.csv, %s.json and %s.summary.csv\n", out_prefix.c_str(), out_prefix.c_str(),
              out_prefix.c_str());
  return 0;
}
