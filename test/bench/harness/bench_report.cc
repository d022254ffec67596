#include "bench_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench_octree_io.h"

namespace atlas::bench {
namespace {

using json = nlohmann::json;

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

const char* VerdictName(const Verdict& v) {
  return v.success                   ? "success"
         : v.correct_reject          ? "correct reject"
         : v.false_accept_nomatch    ? "FALSE ACCEPT (no-match pair)"
         : v.false_accept_wrong_pose ? "FALSE ACCEPT (wrong pose)"
                                     : "missed";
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
          {"total_cpu_s", s.total_cpu},
          {"median_rot_err_deg_success", s.median_rot_err_success},
          {"median_trans_err_m_success", s.median_trans_err_success},
          {"median_centroid_err_m_success", s.median_centroid_err_success}};
}

json RowJson(const ScoredRow& r) {
  const Answer& a = r.answer;
  return {{"param_set", a.param_set},
          {"method", a.method},
          {"scenario", a.scenario},
          {"map", r.truth.map},
          {"overlapping", r.truth.overlapping},
          {"overlap", r.truth.overlap},
          {"reported_match", a.reported_match},
          {"pose_ok", r.verdict.pose_ok},
          {"success", r.verdict.success},
          {"false_accept_nomatch", r.verdict.false_accept_nomatch},
          {"false_accept_wrong_pose", r.verdict.false_accept_wrong_pose},
          {"rot_err_deg", r.errors.rotation_deg},
          {"trans_err_m", r.errors.translation_m},
          {"centroid_err_m", r.errors.centroid_translation_m},
          {"t_err", r.errors.t_err},
          {"time_s", a.time_s},
          {"cpu_s", a.cpu_s},
          {"extent_m", r.truth.extent_m},
          {"occupied_voxels", r.truth.occupied_voxels},
          {"stages", a.stages},
          {"scores", a.scores},
          {"reason", a.reason},
          {"T_est", MatrixText(a.T_est)}};
}

std::string SummaryCsv(const std::string& runner, const std::vector<Summary>& summaries) {
  std::string text =
      "runner,param_set,scenarios,overlapping,successes,success_rate,pose_ok,non_overlapping,"
      "correct_rejects,false_accept_nomatch,false_accept_wrong_pose,median_time_s,p90_time_s,"
      "total_time_s,total_cpu_s,median_trans_err_m_success,median_centroid_err_m_success\n";
  for (const Summary& s : summaries) {
    std::ostringstream line;
    line << runner << "," << CsvField(s.param_set) << "," << s.scenarios << "," << s.overlapping
         << "," << s.successes << "," << Number(s.success_rate) << "," << s.pose_ok << ","
         << s.non_overlapping << "," << s.correct_rejects << "," << s.false_accept_nomatch << ","
         << s.false_accept_wrong_pose << "," << Number(s.median_time) << "," << Number(s.p90_time)
         << "," << Number(s.total_time) << "," << Number(s.total_cpu) << ","
         << Number(s.median_trans_err_success) << "," << Number(s.median_centroid_err_success)
         << "\n";
    text += line.str();
  }
  return text;
}

}  // namespace

std::string CsvLine(const ScoredRow& row) {
  const Answer& a = row.answer;
  const ScenarioTruth& t = row.truth;
  const Verdict& v = row.verdict;
  std::ostringstream out;
  out << CsvField(a.runner) << "," << CsvField(a.param_set) << "," << CsvField(a.method) << ","
      << CsvField(a.scenario) << "," << CsvField(t.map) << "," << CsvField(t.kind) << ","
      << CsvField(t.tags) << "," << Number(t.resolution) << "," << (t.overlapping ? 1 : 0) << ","
      << Number(t.overlap) << "," << Number(t.noise_sigma) << "," << Number(t.dropout) << ","
      << Number(t.yaw_deg) << "," << (a.reported_match ? 1 : 0) << "," << (v.pose_ok ? 1 : 0) << ","
      << (v.success ? 1 : 0) << "," << (v.false_accept_nomatch ? 1 : 0) << ","
      << (v.false_accept_wrong_pose ? 1 : 0) << "," << Number(row.errors.rotation_deg) << ","
      << Number(row.errors.translation_m) << "," << Number(row.errors.t_err) << ","
      << Number(a.time_s) << "," << Number(a.cpu_s) << "," << CsvField(a.stages) << ","
      << CsvField(a.scores) << "," << CsvField(a.reason) << "," << MatrixText(a.T_est) << ","
      << CsvField(a.notes) << "," << Number(row.errors.centroid_translation_m) << ","
      << Number(kRotationToleranceDeg) << "," << Number(row.translation_tolerance_m) << ","
      << Number(t.extent_m) << "," << t.occupied_voxels;
  return out.str();
}

std::string KeyValueText(const std::vector<std::pair<std::string, double>>& values,
                         int significant) {
  std::string text;
  for (const auto& [key, value] : values) {
    text += (text.empty() ? "" : ";") + key + "=" + Number(value, significant);
  }
  return text;
}

Summary Summarize(const std::string& param_set, const std::vector<ScoredRow>& rows) {
  Summary s;
  s.param_set = param_set;
  std::vector<double> times, rot, trans, centroid;
  for (const ScoredRow& row : rows) {
    if (row.answer.param_set != param_set) continue;
    ++s.scenarios;
    times.push_back(row.answer.time_s);
    s.total_time += row.answer.time_s;
    s.total_cpu += row.answer.cpu_s;
    if (row.truth.overlapping) {
      ++s.overlapping;
      s.successes += row.verdict.success;
      s.pose_ok += row.verdict.pose_ok;
      s.false_accept_wrong_pose += row.verdict.false_accept_wrong_pose;
      if (row.verdict.success) {
        rot.push_back(row.errors.rotation_deg);
        trans.push_back(row.errors.translation_m);
        centroid.push_back(row.errors.centroid_translation_m);
      }
    } else {
      ++s.non_overlapping;
      s.correct_rejects += row.verdict.correct_reject;
      s.false_accept_nomatch += row.verdict.false_accept_nomatch;
    }
  }
  s.success_rate = s.overlapping == 0 ? 0.0 : static_cast<double>(s.successes) / s.overlapping;
  s.median_time = Percentile(times, 50);
  s.p90_time = Percentile(times, 90);
  s.median_rot_err_success = Percentile(rot, 50);
  s.median_trans_err_success = Percentile(trans, 50);
  s.median_centroid_err_success = Percentile(centroid, 50);
  return s;
}

std::vector<std::string> ParamSets(const std::vector<ScoredRow>& rows) {
  std::vector<std::string> sets;
  for (const ScoredRow& row : rows) {
    if (std::find(sets.begin(), sets.end(), row.answer.param_set) == sets.end()) {
      sets.push_back(row.answer.param_set);
    }
  }
  return sets;
}

std::string TableHeader() {
  char line[256];
  std::snprintf(line, sizeof(line), "%-12s %-34s %5s %6s %5s %8s %8s %8s %7s %7s %s", "set",
                "scenario", "r", "match", "ok", "rot_deg", "cent_m", "orig_m", "T_err", "time_s",
                "verdict / reason");
  return line;
}

std::string TableLine(const ScoredRow& row) {
  char line[320];
  std::snprintf(line, sizeof(line), "%-12s %-34s %5.3f %6s %5s %8.3f %8.3f %8.3f %7.3f %7.2f %s",
                row.answer.param_set.c_str(), row.answer.scenario.c_str(), row.truth.overlap,
                row.answer.reported_match ? "yes" : "no", row.verdict.pose_ok ? "yes" : "no",
                row.errors.rotation_deg, row.errors.centroid_translation_m,
                row.errors.translation_m, row.errors.t_err, row.answer.time_s,
                VerdictName(row.verdict));
  return std::string(line) + (row.answer.reason.empty() ? "" : " / " + row.answer.reason);
}

std::string SummaryHeader() {
  char line[256];
  std::snprintf(line, sizeof(line), "%-12s %9s %9s %7s %9s %9s %9s %8s %8s %8s", "set", "success",
                "rate", "pose_ok", "fa_nomat", "fa_wrong", "rejects", "med_s", "p90_s", "med_cent");
  return line;
}

std::string SummaryLine(const Summary& s) {
  char line[256];
  std::snprintf(
      line, sizeof(line), "%-12s %5d/%-3d %9.3f %7d %5d/%-3d %9d %5d/%-3d %8.2f %8.2f %8.3f",
      s.param_set.c_str(), s.successes, s.overlapping, s.success_rate, s.pose_ok,
      s.false_accept_nomatch, s.non_overlapping, s.false_accept_wrong_pose, s.correct_rejects,
      s.non_overlapping, s.median_time, s.p90_time, s.median_centroid_err_success);
  return line;
}

absl::Status WriteReport(const std::string& prefix, const std::string& runner,
                         const std::string& command, const std::vector<ScoredRow>& rows) {
  std::string csv = std::string(kCsvHeader) + "\n";
  for (const ScoredRow& row : rows) csv += CsvLine(row) + "\n";
  if (absl::Status s = WriteTextFile(prefix + ".csv", csv); !s.ok()) return s;

  std::vector<Summary> summaries;
  for (const std::string& set : ParamSets(rows)) summaries.push_back(Summarize(set, rows));
  json out;
  out["runner"] = runner;
  out["command"] = command;
  out["notes"] = kRuleText;
  out["summary"] = json::array();
  for (const Summary& s : summaries) out["summary"].push_back(SummaryJson(s));
  out["rows"] = json::array();
  for (const ScoredRow& row : rows) out["rows"].push_back(RowJson(row));
  if (absl::Status s = WriteTextFile(prefix + ".json", out.dump(2) + "\n"); !s.ok()) return s;
  return WriteTextFile(prefix + ".summary.csv", SummaryCsv(runner, summaries));
}

}  // namespace atlas::bench
