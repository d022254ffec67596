// atlas_bench_score: scores another runner's raw answers (the Open3D peer's) with the harness's
// one success rule, and writes the same result files as atlas_bench_align.
//
//   atlas_bench_score --scenarios DIR --answers ANSWERS.jsonl [--out PREFIX]
//
// ANSWERS.jsonl holds one JSON object per scenario (format: bench_scoring.h); the truth of each
// comes from DIR/<scenario>/truth.json. Writes PREFIX.csv, PREFIX.json and PREFIX.summary.csv
// (default prefix: ./peer) and prints the scored table and the summary.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "bench_cli.h"
#include "bench_octree_io.h"
#include "bench_report.h"
#include "bench_scoring.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::string scenarios_dir, answers_path, out_prefix = "peer";
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  CLI::App app("Scores a runner's raw answers against the generated scenarios' truth.",
               "atlas_bench_score");
  app.add_option("--scenarios", scenarios_dir, "generated scenario directory")->required();
  app.add_option("--answers", answers_path, "answers, one JSON object per line")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_prefix, "output prefix (PREFIX.csv, .json, .summary.csv)");
  if (const int rc = atlas::bench::ParseCommandLine(app, argc, argv); rc >= 0) return rc;

  auto text = atlas::bench::ReadTextFile(answers_path);
  if (!text.ok()) {
    std::cerr << text.status() << "\n";
    return 1;
  }
  auto answers = atlas::bench::ParseAnswers(*text);
  if (!answers.ok()) {
    std::cerr << answers_path << ": " << answers.status() << "\n";
    return 1;
  }
  if (answers->empty()) {
    std::cerr << answers_path << ": no answers\n";
    return 1;
  }
  std::vector<atlas::bench::ScoredRow> rows;
  std::printf("%s\n", atlas::bench::TableHeader().c_str());
  for (const atlas::bench::Answer& answer : *answers) {
    auto truth =
        atlas::bench::LoadScenarioTruth((fs::path(scenarios_dir) / answer.scenario).string());
    if (!truth.ok()) {
      std::cerr << answer.scenario << ": " << truth.status() << "\n";
      return 1;
    }
    rows.push_back(atlas::bench::Score(answer, *truth));
    std::printf("%s\n", atlas::bench::TableLine(rows.back()).c_str());
  }
  std::printf("\n%s\n", atlas::bench::SummaryHeader().c_str());
  for (const std::string& set : atlas::bench::ParamSets(rows)) {
    std::printf("%s\n", atlas::bench::SummaryLine(atlas::bench::Summarize(set, rows)).c_str());
  }
  if (absl::Status s =
          atlas::bench::WriteReport(out_prefix, rows.front().answer.runner, command, rows);
      !s.ok()) {
    std::cerr << s << "\n";
    return 1;
  }
  std::printf("wrote %s.csv, %s.json and %s.summary.csv\n", out_prefix.c_str(), out_prefix.c_str(),
              out_prefix.c_str());
  return 0;
}
