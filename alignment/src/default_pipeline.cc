#include "default_pipeline.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "default_stages.h"
#include "height_search.h"
#include "terrain_search.h"
#include "yaw_search.h"

namespace atlas::alignment {
namespace {

LeveledMap Leveled(const YawMap& map) {
  return LeveledMap{&map.points_level, &map.normals_level, &map.free_columns_level,
                    map.free_sample_cell, map.working_resolution};
}

// The prior as the yaw search sees it: a yaw window and where the model's centre may land.
SearchWindow WindowOf(const DefaultPair& pair, const PosePrior& prior) {
  const Eigen::Isometry3d T_level = pair.ToLevel(prior.T_scene_model);
  SearchWindow window;
  window.yaw = std::atan2(T_level.linear()(1, 0), T_level.linear()(0, 0));
  window.max_yaw = prior.max_rotation_deg * M_PI / 180.0;
  const Eigen::Vector3d centre_level = pair.model().leveling.R_level_map * pair.model().centroid;
  window.centre_xy = (T_level * centre_level).head<2>();
  window.max_distance = prior.max_translation;
  return window;
}

StageOutcome SearchYaw(const DefaultPair& pair, const SearchWindow* window,
                       std::vector<YawHypothesis>* peaks, AlignResult* result) {
  const PipelineContext& context = pair.context();
  context.Report("yaw_search", 0.2);
  YawSearchStats stats;
  {
    StageTimer timer(*result, "yaw_search");
    *peaks = YawSearcher(pair.params().search)
                 .Search(
                     Leveled(pair.scene()), Leveled(pair.model()), context.threads(),
                     [&context] { return !context.ShouldStop(); }, &stats, nullptr, window);
  }
  result->scores["yaw_steps"] = stats.yaw_steps;
  result->scores["search_cell"] = stats.cell;
  result->scores["search_grid_cells"] = static_cast<double>(stats.grid_x) * stats.grid_y;
  result->scores["coarse_yaw_steps"] = stats.coarse_yaw_steps;
  if (stats.stopped_early && peaks->empty()) return context.StopRefusal("yaw_search");
  if (peaks->empty()) {
    return Refusal{AlignReason::kNoHypothesis,
                   window != nullptr
                       ? "yaw search found no hypothesis inside the prior's window"
                       : "yaw search found no hypothesis (no wall structure in one of the maps)"};
  }
  result->scores["hypotheses"] = static_cast<double>(peaks->size());
  return std::nullopt;
}

// The terrain search's hypotheses that are not among `known` already.
std::vector<YawHypothesis> SearchTerrain(const DefaultPair& pair, const SearchWindow* window,
                                         const std::vector<YawHypothesis>& known,
                                         AlignResult* result) {
  const PipelineContext& context = pair.context();
  context.Report("terrain_search", 0.7);
  TerrainSearchStats stats;
  std::vector<YawHypothesis> terrain;
  {
    StageTimer timer(*result, "terrain_search");
    terrain = TerrainSearcher(pair.params().terrain)
                  .Search(
                      pair.scene().ground_level, pair.model().ground_level, context.threads(),
                      [&context] { return !context.ShouldStop(); }, &stats, nullptr, window);
  }
  result->scores["terrain_signal"] = std::min(stats.scene_signal, stats.model_signal);
  result->scores["terrain_yaw_steps"] = stats.yaw_steps;
  const PeakParams same = TerrainPeaks(pair.params().terrain);
  std::vector<YawHypothesis> added;
  for (const YawHypothesis& h : terrain) {
    const bool seen = std::any_of(known.begin(), known.end(), [&](const YawHypothesis& o) {
      return SameHypothesis(o, h, same);
    });
    if (!seen) added.push_back(h);
  }
  result->scores["terrain_hypotheses"] = static_cast<double>(added.size());
  return added;
}

// Each yaw peak becomes one candidate per height peak.
StageOutcome SearchHeights(const DefaultPair& pair, const std::vector<YawHypothesis>& peaks,
                           int first_rank, std::vector<Candidate>* candidates,
                           AlignResult* result) {
  pair.context().Report("height", 0.5);
  {
    StageTimer timer(*result, "height");
    const YawMap& scene = pair.scene();
    const YawMap& model = pair.model();
    const HeightSearcher heights(scene.points_level, scene.normals_level, scene.working_resolution,
                                 pair.params().height);
    for (size_t i = 0; i < peaks.size(); ++i) {
      for (const HeightPeak& h : heights.Search(model.points_level, model.normals_level,
                                                peaks[i].yaw, peaks[i].translation)) {
        Candidate c;
        c.peak = peaks[i];
        c.rank = first_rank + static_cast<int>(i);
        c.dz = h.dz;
        candidates->push_back(std::move(c));
      }
    }
  }
  result->scores["candidates"] = static_cast<double>(candidates->size());
  if (candidates->empty()) {
    return Refusal{AlignReason::kNoHypothesis,
                   "no yaw hypothesis puts the model over a scene column (no height found)"};
  }
  return pair.context().StopRefusal("height");
}

// The prior's window, measured like the distinctness of two poses (at the model centroid).
bool InsidePrior(const DefaultPair& pair, const PosePrior& prior, const Eigen::Isometry3d& T) {
  return RotationErrorDeg(T, prior.T_scene_model) <= prior.max_rotation_deg &&
         pair.CentroidDistance(T, prior.T_scene_model) <= prior.max_translation;
}

// ICP and verification per candidate from `first` on, in parallel over candidates within the
// thread budget.
void EvaluateCandidates(const DefaultPair& pair, const PosePrior* prior, size_t first,
                        std::vector<Candidate>* candidates, AlignResult* result) {
  pair.context().Report("icp", 0.6);
  StageTimer timer(*result, "icp_verify");
  const int64_t n = static_cast<int64_t>(candidates->size());
#pragma omp parallel for num_threads(pair.context().threads()) schedule(dynamic, 1)
  for (int64_t i = static_cast<int64_t>(first); i < n; ++i) {
    if (pair.context().ShouldStop()) continue;
    Candidate& c = (*candidates)[i];
    Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
    initial.linear() = Eigen::AngleAxisd(c.peak.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    initial.translation() = Eigen::Vector3d(c.peak.translation.x(), c.peak.translation.y(), c.dz);
    pair.RefineAndVerify(initial, &c);
    if (c.evaluated && prior != nullptr && c.verification.passes &&
        !InsidePrior(pair, *prior, c.T_scene_model)) {
      c.verification.passes = false;
      c.verification.failure = "outside the prior's window";
    }
  }
}

// The best passing candidate, which must beat the second distinct passing one by the margin.
StageOutcome Decide(const DefaultPair& pair, const std::vector<Candidate>& candidates,
                    const Candidate** chosen, AlignResult* result) {
  std::vector<const Candidate*> evaluated, passing;
  for (const auto& c : candidates) {
    if (!c.evaluated) continue;
    evaluated.push_back(&c);
    if (c.verification.passes) passing.push_back(&c);
  }
  if (evaluated.empty()) return pair.context().StopRefusal("icp_verify");
  auto by_score = [](const Candidate* a, const Candidate* b) {
    return a->verification.score > b->verification.score;
  };
  std::sort(passing.begin(), passing.end(), by_score);
  std::sort(evaluated.begin(), evaluated.end(), by_score);
  result->scores["passing_hypotheses"] = static_cast<double>(passing.size());
  result->scores["finest_skipped"] = static_cast<double>(std::count_if(
      candidates.begin(), candidates.end(), [](const Candidate& c) { return c.finest_skipped; }));
  const bool all_evaluated = evaluated.size() == candidates.size();
  if (passing.empty()) {
    const Candidate& best = *evaluated.front();
    best.verification.ExportScores(&result->scores);
    result->T_scene_model = best.T_scene_model.matrix();
    result->verification_score = best.verification.score;
    std::ostringstream why;
    why << (all_evaluated ? "" : "time budget exhausted; ")
        << "no hypothesis passed occupancy verification (" << evaluated.size()
        << " tried); best: " << best.verification.failure;
    // A stopped run may have missed the passing candidate: say that it stopped.
    const AlignReason code = all_evaluated ? AlignReason::kNoOverlap : pair.context().StopReason();
    return Refusal{code == AlignReason::kNone ? AlignReason::kNoOverlap : code, why.str()};
  }
  const Candidate& best = *passing.front();
  const Candidate* second = nullptr;
  for (size_t i = 1; i < passing.size() && second == nullptr; ++i) {
    if (!pair.SamePose(passing[i]->T_scene_model, best.T_scene_model)) second = passing[i];
  }
  result->runner_up_score = second != nullptr ? second->verification.score : 0.0;
  result->scores["second_score"] = result->runner_up_score;
  result->scores["yaw_rank"] = best.rank;
  result->scores["icp_rms"] = best.icp.rms;
  *chosen = &best;
  const double margin = pair.params().verify.margin;
  if (second == nullptr || second->verification.score <= (1.0 - margin) * best.verification.score) {
    return std::nullopt;
  }
  best.verification.ExportScores(&result->scores);
  result->T_scene_model = best.T_scene_model.matrix();
  result->verification_score = best.verification.score;
  std::ostringstream why;
  why.precision(3);
  why << "ambiguous: two distinct poses pass verification (scores " << best.verification.score
      << " and " << second->verification.score << ", "
      << RotationErrorDeg(best.T_scene_model, second->T_scene_model) << " deg / "
      << pair.CentroidDistance(best.T_scene_model, second->T_scene_model)
      << " m apart at the model centroid; margin " << margin << ")";
  return Refusal{AlignReason::kAmbiguous, why.str()};
}

// Heights, ICP and verification for `peaks` (ranked from first_rank on) added to the candidates,
// then the decision over all of them.
StageOutcome EvaluateHypotheses(const DefaultPair& pair, const PosePrior* prior,
                                const std::vector<YawHypothesis>& peaks, int first_rank,
                                std::vector<Candidate>* candidates, const Candidate** best,
                                AlignResult* result) {
  const size_t first = candidates->size();
  if (StageOutcome r = SearchHeights(pair, peaks, first_rank, candidates, result)) return r;
  EvaluateCandidates(pair, prior, first, candidates, result);
  return Decide(pair, *candidates, best, result);
}

// Refusals that the ground's shape may overturn: the wall images gave nothing, nothing that
// verification could tell apart, or only a pose that is not pinned (wrong, as a rule, when the
// true overlap is open ground).
bool TerrainMayHelp(const StageOutcome& outcome) {
  return outcome &&
         (outcome->code == AlignReason::kNoHypothesis || outcome->code == AlignReason::kNoOverlap ||
          outcome->code == AlignReason::kAmbiguous || outcome->code == AlignReason::kUnconstrained);
}

// Heights, ICP, verification, the decision and the acceptance checks, over all candidates with
// `peaks` added.
StageOutcome EvaluateAndAccept(const DefaultPair& pair, const PosePrior* prior,
                               const std::vector<YawHypothesis>& peaks, int first_rank,
                               std::vector<Candidate>* candidates, AlignResult* result) {
  const Candidate* best = nullptr;
  if (StageOutcome r =
          EvaluateHypotheses(pair, prior, peaks, first_rank, candidates, &best, result)) {
    return r;
  }
  return AcceptPose(pair, *best, result);
}

// Walls first; the terrain search runs only when they do not decide, so the pairs that walls
// align pay nothing for it.
StageOutcome RunStages(const DefaultPair& pair, const PosePrior* prior, AlignResult* result) {
  if (StageOutcome r = CheckPointCounts(pair.scene(), pair.model(), result)) return r;
  if (StageOutcome r = pair.context().StopRefusal("prepare")) return r;
  std::optional<SearchWindow> window;
  if (prior != nullptr) window = WindowOf(pair, *prior);
  const SearchWindow* within = window ? &*window : nullptr;
  std::vector<YawHypothesis> peaks;
  StageOutcome outcome = SearchYaw(pair, within, &peaks, result);
  if (outcome && !TerrainMayHelp(outcome)) return outcome;
  std::vector<Candidate> candidates;
  if (!outcome) outcome = EvaluateAndAccept(pair, prior, peaks, 0, &candidates, result);
  if (!TerrainMayHelp(outcome) || pair.context().ShouldStop()) return outcome;
  const std::vector<YawHypothesis> more = SearchTerrain(pair, within, peaks, result);
  if (more.empty()) return outcome;
  return EvaluateAndAccept(pair, prior, more, static_cast<int>(peaks.size()), &candidates, result);
}

}  // namespace

AlignResult RunDefaultPipeline(const YawMap& scene, const YawMap& model,
                               const YawSearchParams& params, const PipelineContext& context,
                               const PosePrior* prior) {
  AlignResult result;
  result.method = "default";
  const DefaultPair pair(scene, model, params, context);
  FinishRun(RunStages(pair, prior, &result), context, &result);
  return result;
}

}  // namespace atlas::alignment
