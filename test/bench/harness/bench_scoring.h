// Scoring of a runner's raw answers against a generated scenario's truth. Every runner is scored
// here, with the rule of bench_metrics.h: atlas_bench_align scores its own answers in process,
// atlas_bench_score scores the answers another runner (the Open3D peer) wrote as JSON lines.
//
// Answer file (JSON lines, one object per scenario):
//   {"runner": "peer", "param_set": "open3d", "method": "...", "scenario": "fr079_west",
//    "reported_match": true, "T_est": [16 row-major numbers, T_scene_model],
//    "time_s": 1.2, "cpu_s": 2.3, "stages": "a=0.1;b=0.2", "scores": "fitness=0.4",
//    "reason": "", "notes": "..."}
//
// Thread safety: free functions on values; LoadScenarioTruth reads files, safe on different dirs.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/frames.h"
#include "bench_metrics.h"

namespace atlas::bench {

// What one runner answered on one scenario, before scoring.
struct Answer {
  std::string runner = "ours";  // who answered: "ours" or "peer"
  std::string param_set, method, scenario;
  bool reported_match = false;
  Eigen::Matrix4d T_est = Eigen::Matrix4d::Identity();  // estimated T_scene_model
  double time_s = 0.0;                                  // wall clock, seconds
  double cpu_s = 0.0;  // process CPU time, all threads, seconds (the machine may be shared)
  std::string stages, scores, reason, notes;  // stages and scores as "key=value;..."
};

// The part of a scenario's truth.json the scoring and the report need.
struct ScenarioTruth {
  std::string map, kind, tags;  // tags joined with ';'
  double resolution = 0.0;      // metres
  bool overlapping = true;      // false: the right answer is "no match"
  double overlap = 0.0, noise_sigma = 0.0, dropout = 0.0;
  double yaw_deg = 0.0;  // yaw of the suite's move, degrees
  alignment::Transform T_scene_model = alignment::Transform::Identity();
  Eigen::Vector3d centroid_model = Eigen::Vector3d::Zero();  // model frame, metres
  double extent_m = 0.0;       // larger horizontal side of the pair's data, metres
  size_t occupied_voxels = 0;  // scene + model occupied voxels, full resolution
};

// Reads <scenario_dir>/truth.json; a truth.json written before the centroid and extent were
// recorded gets them measured from scene.bt and model.bt.
absl::StatusOr<ScenarioTruth> LoadScenarioTruth(const std::string& scenario_dir);

struct ScoredRow {
  Answer answer;
  ScenarioTruth truth;
  PoseErrors errors;
  Verdict verdict;
  double translation_tolerance_m = 0.0;  // the centroid tolerance at this resolution, metres
};
ScoredRow Score(const Answer& answer, const ScenarioTruth& truth);

// Parses an answer file (format above); INVALID_ARGUMENT names the line and field.
absl::StatusOr<std::vector<Answer>> ParseAnswers(const std::string& json_lines);

}  // namespace atlas::bench
