// atlasctl align SCENE MODEL [--method NAME] [--params FILE] [--json]  (offline, no server)
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "atlas/alignment/aligner.h"
#include "atlas/alignment/frames.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/client/params_json.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

struct AlignOptions {
  std::string scene;
  std::string model;
  std::string method;
  std::string params_file;
  bool json = false;
};

// Reads and decodes one OctoMap file; the format comes from the extension.
absl::StatusOr<std::unique_ptr<octomap::OcTree>> LoadOctree(const std::string& path) {
  const std::optional<alignment::OctreeFormat> format = alignment::FormatFromPath(path);
  if (!format) {
    return absl::InvalidArgumentError(absl::StrCat("cannot tell the format of '", path,
                                                   "': the file name must end in .bt or .ot"));
  }
  absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  absl::StatusOr<std::unique_ptr<octomap::OcTree>> tree = alignment::DecodeOctree(*bytes, *format);
  if (!tree.ok()) {
    return absl::Status(tree.status().code(), absl::StrCat(path, ": ", tree.status().message()));
  }
  return tree;
}

nlohmann::json ResultJson(const alignment::AlignResult& r) {
  nlohmann::json matrix = nlohmann::json::array();
  for (const double v : alignment::RowMajorFromMatrix(r.T_scene_model)) matrix.push_back(v);
  nlohmann::json scores = nlohmann::json::object();
  for (const auto& [name, value] : r.scores) scores[name] = value;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, seconds] : r.stage_seconds) {
    // A stage that ran twice (e.g. refinement per hypothesis) adds up.
    stages[name] = stages.value(name, 0.0) + seconds;
  }
  nlohmann::json information = nlohmann::json::array();  // 6 x 6, row-major
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) information.push_back(r.information(row, col));
  }
  return {{"success", r.success},
          {"T_scene_model", matrix},
          {"scores", scores},
          {"stages", stages},
          {"reason", r.reason},
          {"reason_code", std::string(alignment::AlignReasonName(r.reason_code))},
          {"method", r.method},
          {"information", information},
          {"overlap", r.overlap},
          {"verification_score", r.verification_score},
          {"runner_up_score", r.runner_up_score},
          {"total_seconds", r.total_seconds}};
}

void PrintSummary(const alignment::AlignResult& r) {
  std::cout << "method:   " << r.method << "\n";
  std::cout << "result:   " << (r.success ? "matched" : "no match") << "\n";
  if (!r.success) {
    std::cout << "reason:   " << r.reason << " (" << alignment::AlignReasonName(r.reason_code)
              << ")\n";
  }
  std::cout << absl::StrFormat("overlap:  %.3f (verification score %.3f, runner-up %.3f)\n",
                               r.overlap, r.verification_score, r.runner_up_score);
  const Eigen::Matrix4d& m = r.T_scene_model;
  std::cout << (r.success ? "T_scene_model:\n" : "T_scene_model (not accepted):\n");
  for (int i = 0; i < 4; ++i) {
    std::cout << absl::StrFormat("  % 10.6f % 10.6f % 10.6f % 12.6f\n", m(i, 0), m(i, 1), m(i, 2),
                                 m(i, 3));
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  const double angle = std::acos(std::clamp((rot.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
  std::cout << absl::StrFormat("  rotation %.2f deg, translation (%.3f, %.3f, %.3f) m\n", angle,
                               m(0, 3), m(1, 3), m(2, 3));
  if (!r.scores.empty()) {
    std::cout << "scores:\n";
    for (const auto& [name, value] : r.scores) std::cout << "  " << name << " = " << value << "\n";
  }
  std::cout << "stages:\n";
  for (const auto& [name, seconds] : r.stage_seconds) {
    std::cout << absl::StrFormat("  %-24s %8.3f s\n", name, seconds);
  }
  std::cout << absl::StrFormat("total:    %.3f s\n", r.total_seconds);
  std::cout.flush();
}

int RunAlign(const AlignOptions& o) {
  constexpr const char* kCmd = "align";
  alignment::AlignerParams params;
  if (!o.params_file.empty()) {
    absl::StatusOr<std::string> text = ReadFileBytes(o.params_file);
    if (!text.ok()) return ReportError(kCmd, text.status());
    absl::StatusOr<std::vector<FlatParam>> flat = FlattenParamsJson(*text);
    if (!flat.ok())
      return ReportUsage(kCmd, absl::StrCat(o.params_file, ": ", flat.status().message()));
    absl::Status applied = ApplyParams(*flat, params);
    if (!applied.ok())
      return ReportUsage(kCmd, absl::StrCat(o.params_file, ": ", applied.message()));
  }
  if (!o.method.empty()) params.method = o.method;
  const std::vector<std::string> methods = alignment::Aligner::MethodNames();
  if (std::find(methods.begin(), methods.end(), params.method) == methods.end()) {
    return ReportUsage(kCmd, absl::StrCat("unknown method '", params.method,
                                          "' (known: ", absl::StrJoin(methods, ", "), ")"));
  }
  absl::StatusOr<std::unique_ptr<octomap::OcTree>> scene = LoadOctree(o.scene);
  if (!scene.ok()) return ReportError(kCmd, scene.status());
  absl::StatusOr<std::unique_ptr<octomap::OcTree>> model = LoadOctree(o.model);
  if (!model.ok()) return ReportError(kCmd, model.status());

  absl::StatusOr<alignment::Aligner> aligner = alignment::Aligner::Create(params);
  if (!aligner.ok()) return ReportUsage(kCmd, std::string(aligner.status().message()));
  alignment::AlignOptions options;
  std::mutex progress_mutex;
  const bool tty = StderrIsTty();
  if (tty) {
    options.progress = [&progress_mutex](std::string_view stage, double fraction) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      std::cerr << absl::StrFormat("\r\x1b[K[%3d%%] %s",
                                   static_cast<int>(std::lround(fraction * 100)),
                                   std::string(stage))
                << std::flush;
    };
  }
  const alignment::AlignResult result = aligner->Align(**scene, **model, options);
  if (tty) std::cerr << "\r\x1b[K" << std::flush;
  if (o.json) {
    std::cout << ResultJson(result).dump(2) << std::endl;
  } else {
    PrintSummary(result);
  }
  return kExitOk;  // matched or not, the run itself succeeded
}

}  // namespace

void AddAlignCommand(CLI::App& app, const GlobalOptions& /*globals*/, CommandOutcome& outcome) {
  auto options = std::make_shared<AlignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "align", "Offline: find T_scene_model between two OctoMap files (no server)");
  cmd->add_option("SCENE", options->scene, "Scene map (.bt/.ot)")->required();
  cmd->add_option("MODEL", options->model, "Model map (.bt/.ot)")->required();
  cmd->add_option("--method", options->method, "Alignment pipeline (default: \"default\")");
  cmd->add_option("--params", options->params_file,
                  "JSON parameter file; nested objects become dotted keys");
  cmd->add_flag("--json", options->json, "Print one JSON object on stdout");
  cmd->callback([&outcome, options] { outcome.exit_code = RunAlign(*options); });
}

}  // namespace atlas::client
