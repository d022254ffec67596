// The benchmark's result files and console lines, the same for every runner:
//   PREFIX.csv          one row per scenario and parameter set (columns: kCsvHeader)
//   PREFIX.json         the rows, the summaries and the command that made them
//   PREFIX.summary.csv  one row per parameter set
// summarize.py and plot.py read the CSV by column name; new columns go at the end.
//
// Thread safety: free functions on values; WriteReport writes files, one caller per prefix.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "bench_scoring.h"

namespace atlas::bench {

inline constexpr const char* kCsvHeader =
    "runner,param_set,method,scenario,map,kind,tags,resolution,overlapping,overlap,noise_sigma,"
    "dropout,yaw_deg,reported_match,pose_ok,success,false_accept_nomatch,"
    "false_accept_wrong_pose,rot_err_deg,trans_err_m,t_err,time_s,cpu_s,stages,scores,reason,T_est,"
    "notes,centroid_err_m,rot_tol_deg,trans_tol_m,extent_m,occupied_voxels";

// The success rule in words, for the files' notes.
inline constexpr const char* kRuleText =
    "success: overlapping pair, reported match, rotation error <= 1 deg and translation error at "
    "the model's occupied centroid (centroid_err_m) <= max(0.1 m, 2 x resolution); trans_err_m "
    "is the error at the model frame's origin; false_accept_nomatch: match reported on a "
    "non-overlapping pair; false_accept_wrong_pose: match reported with a pose outside the "
    "tolerance";

std::string CsvLine(const ScoredRow& row);

// "key=value;..." (the stages and scores columns), values to `significant` digits.
std::string KeyValueText(const std::vector<std::pair<std::string, double>>& values,
                         int significant);

struct Summary {
  std::string param_set;
  int scenarios = 0, overlapping = 0, successes = 0, pose_ok = 0, non_overlapping = 0;
  int correct_rejects = 0, false_accept_nomatch = 0, false_accept_wrong_pose = 0;
  double success_rate = 0, median_time = 0, p90_time = 0, total_time = 0, total_cpu = 0;
  double median_rot_err_success = 0;       // degrees
  double median_trans_err_success = 0;     // at the model origin, metres
  double median_centroid_err_success = 0;  // at the model centroid, metres
};
// The rows of one parameter set.
Summary Summarize(const std::string& param_set, const std::vector<ScoredRow>& rows);

// The parameter sets of `rows`, in order of first appearance.
std::vector<std::string> ParamSets(const std::vector<ScoredRow>& rows);

// One console line per row under TableHeader(); one per summary under SummaryHeader().
std::string TableHeader();
std::string TableLine(const ScoredRow& row);
std::string SummaryHeader();
std::string SummaryLine(const Summary& summary);

// Writes PREFIX.csv, PREFIX.json and PREFIX.summary.csv; `runner` and `command` go into the JSON.
absl::Status WriteReport(const std::string& prefix, const std::string& runner,
                         const std::string& command, const std::vector<ScoredRow>& rows);

}  // namespace atlas::bench
