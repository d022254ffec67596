// The thesis pipelines, chapter 8 (figure of the pipeline in 8.5): every map is turned into an
// occupied-voxel cloud, preprocessed (8.5.1), the scene gets keypoints and descriptors once, the
// model is cut into blocks (8.5.2) and each block is registered globally (8.5.5 SAC-IA or 8.5.6
// GCC), refined locally (8.5.7 ICP, 8.5.8 OICP or 8.5.9 NDT) and scored (8.5.10). The best
// passing block gives T_scene_model.
#include "thesis_pipeline.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "descriptors.h"
#include "fitness_scores.h"
#include "gcc_grouping.h"
#include "icp_local.h"
#include "keypoints.h"
#include "model_extraction.h"
#include "ndt_local.h"
#include "nearest_index.h"
#include "occupancy_icp.h"
#include "occupancy_verifier.h"
#include "preprocess.h"
#include "sac_ia.h"
#include "thesis_map.h"

namespace atlas::alignment {
namespace {

enum class Global { kSacIa, kGcc };
enum class Local { kIcp, kOicp, kNdt };

struct MethodSpec {
  const char* name;
  const char* keypoints;    // "iss" | "uniform"
  const char* descriptors;  // "shot" | "fpfh"
  Global global;
  Local local;
};

// The thesis default first (ISS + SHOT + SAC-IA + ICP), then its variants (8.5.5-8.5.9).
constexpr MethodSpec kMethods[] = {
    {"thesis-sacia-icp", "iss", "shot", Global::kSacIa, Local::kIcp},
    {"thesis-gcc-icp", "iss", "shot", Global::kGcc, Local::kIcp},
    {"thesis-sacia-oicp", "iss", "shot", Global::kSacIa, Local::kOicp},
    {"thesis-sacia-ndt", "iss", "shot", Global::kSacIa, Local::kNdt},
    {"thesis-fpfh-sacia-icp", "iss", "fpfh", Global::kSacIa, Local::kIcp},
    {"thesis-uniform-sacia-icp", "uniform", "shot", Global::kSacIa, Local::kIcp},
};

std::optional<MethodSpec> FindMethod(std::string_view name) {
  for (const MethodSpec& spec : kMethods) {
    if (name == spec.name) return spec;
  }
  return std::nullopt;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double LocalMaxCorrespondence(const ThesisParams& params, Local local) {
  switch (local) {
    case Local::kOicp:
      return params.oicp.max_correspondence_distance;
    case Local::kNdt:
      return params.ndt.resolution;
    case Local::kIcp:
    default:
      return params.icp.max_correspondence_distance;
  }
}

std::string Format(const char* format, double a, double b = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

StageOutcome CheckClouds(const ThesisMap& scene, const ThesisMap& model, AlignResult* result) {
  if (scene.occupied_points < 3 || model.occupied_points < 3) {
    return Refusal{AlignReason::kTooFewPoints, "a map has no occupied voxels"};
  }
  const StageCloud& s = scene.preprocessed.cloud;
  const StageCloud& m = model.preprocessed.cloud;
  result->scores["scene_points"] = static_cast<double>(s.size());
  result->scores["model_points"] = static_cast<double>(m.size());
  result->scores["scene_floor_found"] = scene.preprocessed.floor.found ? 1.0 : 0.0;
  result->scores["model_floor_found"] = model.preprocessed.floor.found ? 1.0 : 0.0;
  if (s.size() < 3 || m.size() < 3) {
    return Refusal{AlignReason::kTooFewPoints, "too few points after preprocessing"};
  }
  return std::nullopt;
}

// Scene keypoints and descriptors, once for all blocks.
StageOutcome DescribeScene(const MethodSpec& spec, const StageCloud& scene,
                           const ThesisParams& params, const PipelineContext& context,
                           Descriptors* descriptors, AlignResult* result) {
  context.Report("scene_features", 0.15);
  {
    StageTimer timer(*result, "scene_features");
    const StageCloud keypoints =
        DetectKeypoints(spec.keypoints, scene, params.keypoints, context.threads());
    *descriptors = ComputeDescriptors(spec.descriptors, keypoints, scene, params.descriptors,
                                      context.threads());
  }
  result->scores["scene_keypoints"] = static_cast<double>(descriptors->size());
  if (descriptors->size() < 3) {
    return Refusal{AlignReason::kTooFewPoints, "too few scene keypoints with descriptors"};
  }
  return context.StopRefusal("scene_features");
}

// Registers model blocks to the scene (8.5.2-8.5.10): one instance per run; Evaluate() is called
// concurrently from the block threads.
class BlockRegistration {
 public:
  BlockRegistration(const MethodSpec& spec, const StageCloud& scene, const StageCloud& model,
                    const Descriptors& scene_descriptors, const ThesisParams& params,
                    const PipelineContext& context)
      : spec_(spec),
        scene_(scene),
        model_(model),
        scene_descriptors_(scene_descriptors),
        params_(params),
        context_(context),
        scene_index_(scene.points),
        scene_bounds_(CloudBounds(scene)),
        max_range_(ScoreMaxRange(params.scores, LocalMaxCorrespondence(params, spec.local))) {
    // The block level and the stages inside a block share the call's thread budget.
    const int threads = context.threads();
    block_threads_ = std::min(threads, params.blocks.threads > 0 ? params.blocks.threads : threads);
    inner_threads_ = std::max(1, threads / block_threads_);
  }

  BlockGrid Grid() const {
    const double descriptor_radius =
        DescriptorRadius(spec_.descriptors, params_.descriptors, EffectiveResolution(model_));
    const double overlap =
        params_.blocks.overlap > 0.0 ? params_.blocks.overlap : descriptor_radius;
    BlockGrid grid = MakeBlockGrid(CloudBounds(model_), params_.blocks, overlap);
    const int max_blocks = params_.blocks.max_blocks;
    if (max_blocks > 0 && grid.blocks.size() > static_cast<size_t>(max_blocks)) {
      grid.blocks.resize(max_blocks);
    }
    return grid;
  }

  std::vector<BlockHypothesis> Run(const std::vector<ModelBlock>& blocks) {
    total_blocks_ = blocks.size();
    return RunBlocks(
        blocks, block_threads_, params_.blocks.early_stop,
        [this](const ModelBlock& block, int order) { return Evaluate(block, order); },
        [this]() { return context_.ShouldStop(); });
  }

  FitnessScores ScoreWholeModel(const Eigen::Matrix4f& T_scene_model) const {
    return ComputeFitnessScores(model_, T_scene_model, scene_index_, scene_bounds_, max_range_);
  }

 private:
  BlockHypothesis Evaluate(const ModelBlock& block, int order) {
    BlockHypothesis h;
    const StageCloud extended = CropCloud(model_, block.extended);
    Descriptors descriptors;
    if (!Skip(order, &h) && Describe(block, extended, &descriptors, &h) && !Skip(order, &h) &&
        Register(block, extended, descriptors, &h)) {
      Score(extended, order, &h);
    }
    context_.Report("blocks", 0.2 + 0.75 * (order + 1.0) / std::max<size_t>(1, total_blocks_));
    return h;
  }

  // A block after the first one that passed is dropped by RunBlocks anyway, so its remaining
  // stages are skipped (same result, less waiting at the join).
  bool Skip(int order, BlockHypothesis* h) const {
    if (context_.ShouldStop()) {
      h->reason = context_.Cancelled() ? "cancelled" : "out of time";
      return true;
    }
    if (params_.blocks.early_stop && order > first_passed_.load()) {
      h->reason = "superseded";
      return true;
    }
    return false;
  }

  // Keypoints and descriptors of the block; false (with a reason) when it has too few.
  bool Describe(const ModelBlock& block, const StageCloud& extended, Descriptors* descriptors,
                BlockHypothesis* h) const {
    if (IndicesInBox(model_, block.core).size() < static_cast<size_t>(params_.blocks.min_points)) {
      h->reason = "too few points";
      return false;
    }
    // Keypoints on the grown block: at our 5-10 cm resolutions a 3 x 3 m core alone seldom
    // holds the 40 ISS keypoints the research code asked for (at 2 cm it had 16 times more
    // points per square metre); the overlap also gives descriptors their support.
    auto t0 = std::chrono::steady_clock::now();
    const StageCloud keypoints =
        DetectKeypoints(spec_.keypoints, extended, params_.keypoints, inner_threads_);
    h->seconds_keypoints = Seconds(t0);
    h->keypoints = static_cast<int>(keypoints.size());
    if (h->keypoints < params_.blocks.min_keypoints) {
      h->reason = "too few keypoints";
      return false;
    }
    t0 = std::chrono::steady_clock::now();
    *descriptors = ComputeDescriptors(spec_.descriptors, keypoints, extended, params_.descriptors,
                                      inner_threads_);
    h->seconds_descriptors = Seconds(t0);
    if (descriptors->size() < static_cast<size_t>(std::max(3, params_.sac_ia.num_samples))) {
      h->reason = "too few descriptors";
      return false;
    }
    return true;
  }

  // Global registration, then local refinement; false when the global stage found nothing.
  bool Register(const ModelBlock& block, const StageCloud& extended, const Descriptors& descriptors,
                BlockHypothesis* h) const {
    h->evaluated = true;
    auto t0 = std::chrono::steady_clock::now();
    const RegistrationResult global =
        spec_.global == Global::kSacIa
            ? RunSacIa(descriptors, scene_descriptors_, params_.sac_ia,
                       /*seed=*/static_cast<uint32_t>(block.index) * 2654435761u + 1u)
            : RunGcc(descriptors, scene_descriptors_, params_.gcc);
    h->seconds_global = Seconds(t0);
    h->global_fitness = global.fitness;
    h->global_inliers = global.inliers;
    if (!global.converged) {
      h->reason = global.reason;
      return false;
    }
    t0 = std::chrono::steady_clock::now();
    const RegistrationResult local = RefineLocally(extended, global.T_target_source);
    h->seconds_local = Seconds(t0);
    h->local_fitness = local.fitness;
    h->T_scene_model = local.converged ? local.T_target_source : global.T_target_source;
    return true;
  }

  RegistrationResult RefineLocally(const StageCloud& block, const Eigen::Matrix4f& T) const {
    switch (spec_.local) {
      case Local::kOicp:
        return RefineOccupancyIcp(block, scene_, T, params_.oicp);
      case Local::kNdt:
        return RefineNdt(block, scene_, T, params_.ndt);
      case Local::kIcp:
      default:
        return RefineIcp(block, scene_, T, params_.icp);
    }
  }

  void Score(const StageCloud& extended, int order, BlockHypothesis* h) {
    const auto t0 = std::chrono::steady_clock::now();
    h->scores =
        ComputeFitnessScores(extended, h->T_scene_model, scene_index_, scene_bounds_, max_range_);
    h->seconds_scores = Seconds(t0);
    h->passed = PassesValidation(h->scores, params_.scores);
    if (!h->passed) {
      h->reason = Format("rejected: f_s1 %.4f, inlier fraction %.3f", h->scores.f_s1,
                         h->scores.InlierFraction());
      return;
    }
    int current = first_passed_.load();
    while (order < current && !first_passed_.compare_exchange_weak(current, order)) {
    }
  }

  const MethodSpec& spec_;
  const StageCloud& scene_;
  const StageCloud& model_;
  const Descriptors& scene_descriptors_;
  const ThesisParams& params_;
  const PipelineContext& context_;
  const NearestIndex scene_index_;
  const Box scene_bounds_;
  const double max_range_;
  int block_threads_ = 1, inner_threads_ = 1;
  size_t total_blocks_ = 0;
  std::atomic<int> first_passed_{INT_MAX};  // order of the first block that passed so far
};

// Per-stage time summed over blocks (thread time, may exceed the blocks' wall time).
void RecordBlockTimes(const MethodSpec& spec, const std::vector<BlockHypothesis>& outcomes,
                      AlignResult* result) {
  double sums[5] = {0, 0, 0, 0, 0};
  int evaluated = 0, passed = 0;
  for (const BlockHypothesis& h : outcomes) {
    sums[0] += h.seconds_keypoints;
    sums[1] += h.seconds_descriptors;
    sums[2] += h.seconds_global;
    sums[3] += h.seconds_local;
    sums[4] += h.seconds_scores;
    evaluated += h.evaluated ? 1 : 0;
    passed += h.passed ? 1 : 0;
  }
  result->stage_seconds.emplace_back("blocks.keypoints", sums[0]);
  result->stage_seconds.emplace_back("blocks.descriptors", sums[1]);
  result->stage_seconds.emplace_back(spec.global == Global::kSacIa ? "blocks.sac_ia" : "blocks.gcc",
                                     sums[2]);
  result->stage_seconds.emplace_back(spec.local == Local::kIcp    ? "blocks.icp"
                                     : spec.local == Local::kOicp ? "blocks.oicp"
                                                                  : "blocks.ndt",
                                     sums[3]);
  result->stage_seconds.emplace_back("blocks.scores", sums[4]);
  result->scores["blocks_tried"] = static_cast<double>(outcomes.size());
  result->scores["blocks_evaluated"] = evaluated;
  result->scores["blocks_passed"] = passed;
}

// The shown hypothesis's scores, and the same scores over the whole model for comparison
// across methods.
void ExportHypothesis(const BlockHypothesis& h, const BlockRegistration& registration,
                      AlignResult* result) {
  result->T_scene_model = h.T_scene_model.cast<double>();
  result->scores["f_s"] = h.scores.f_s;
  result->scores["f_s1"] = h.scores.f_s1;
  result->scores["f_s2"] = h.scores.f_s2;
  result->scores["fitness"] = h.local_fitness;
  result->scores["global_fitness"] = h.global_fitness;
  result->scores["global_inliers"] = h.global_inliers;
  result->scores["inliers"] = h.scores.correspondences;
  result->scores["block_points"] = h.scores.model_points;
  result->scores["overlap_points"] = h.scores.overlap_points;
  result->scores["block_index"] = h.block_index;
  result->scores["block_order"] = h.order;
  StageTimer timer(*result, "model_scores");
  const FitnessScores whole = registration.ScoreWholeModel(h.T_scene_model);
  result->scores["model_f_s"] = whole.f_s;
  result->scores["model_f_s1"] = whole.f_s1;
  result->scores["model_f_s2"] = whole.f_s2;
  result->scores["model_inlier_fraction"] = whole.InlierFraction();
}

// Our addition to 8.5.10 (ThesisScoreParams::occupancy_check): the default pipeline's
// occupancy verification of the selected pose.
StageOutcome CheckOccupancy(const ThesisMap& scene, const ThesisMap& model,
                            const BlockHypothesis& best, const ThesisParams& params,
                            const PipelineContext& context, AlignResult* result) {
  if (!params.scores.occupancy_check) return std::nullopt;
  context.Report("occupancy_verify", 0.95);
  Verification v;
  {
    StageTimer timer(*result, "occupancy_verify");
    v = OccupancyVerifier(params.verify)
            .Verify(scene.verify.view(), model.verify.view(),
                    Eigen::Isometry3d(result->T_scene_model));
  }
  v.ExportScores(&result->scores);
  result->verification_score = v.score;
  result->overlap = v.overlap_scene;  // the scene is the smaller map
  if (v.passes) return std::nullopt;
  return Refusal{AlignReason::kNoOverlap,
                 Format("block %.0f passed f_s validation but occupancy verification refused "
                        "its pose: ",
                        best.block_index) +
                     v.failure};
}

// Why no block gave an accepted pose.
Refusal NoBlockPassed(const std::vector<BlockHypothesis>& outcomes, size_t blocks, int shown,
                      const ThesisParams& params, const PipelineContext& context) {
  if (blocks == 0) return {AlignReason::kNoHypothesis, "the model gave no blocks"};
  int evaluated = 0;
  for (const BlockHypothesis& h : outcomes) evaluated += h.evaluated ? 1 : 0;
  if (context.ShouldStop() && evaluated < static_cast<int>(blocks)) {
    const AlignReason code = context.StopReason();
    return {code, Format(code == AlignReason::kCancelled
                             ? "cancelled after %.0f evaluated blocks; none passed validation"
                             : "out of time after %.0f evaluated blocks; none passed validation",
                         evaluated)};
  }
  if (evaluated == 0) {
    return {AlignReason::kTooFewPoints, "no block had enough points and keypoints (min " +
                                            std::to_string(params.blocks.min_points) + " points, " +
                                            std::to_string(params.blocks.min_keypoints) +
                                            " keypoints)"};
  }
  if (shown >= 0) {
    return {AlignReason::kNoOverlap,
            Format("no block passed validation; best f_s1 %.4f m^2 (threshold %.4f)",
                   outcomes[shown].scores.f_s1, params.scores.fs1_max)};
  }
  return {AlignReason::kNoHypothesis, "no block gave a hypothesis"};
}

StageOutcome RunStages(const MethodSpec& spec, const ThesisMap& scene_map,
                       const ThesisMap& model_map, const ThesisParams& params,
                       const PipelineContext& context, AlignResult* result) {
  if (StageOutcome r = CheckClouds(scene_map, model_map, result)) return r;
  if (StageOutcome r = context.StopRefusal("preprocess")) return r;
  const StageCloud& scene = scene_map.preprocessed.cloud;
  const StageCloud& model = model_map.preprocessed.cloud;
  Descriptors scene_descriptors;
  if (StageOutcome r = DescribeScene(spec, scene, params, context, &scene_descriptors, result)) {
    return r;
  }
  BlockRegistration registration(spec, scene, model, scene_descriptors, params, context);
  const BlockGrid grid = registration.Grid();
  result->scores["blocks_total"] = static_cast<double>(grid.blocks.size());
  context.Report("blocks", 0.2);
  std::vector<BlockHypothesis> outcomes;
  {
    StageTimer timer(*result, "blocks");
    outcomes = registration.Run(grid.blocks);
  }
  RecordBlockTimes(spec, outcomes, result);
  // 8.5.10: the best hypothesis over all blocks.
  const int best = SelectBestHypothesis(outcomes);
  const int shown = best >= 0 ? best : SelectClosestHypothesis(outcomes);
  if (shown >= 0) ExportHypothesis(outcomes[shown], registration, result);
  if (best < 0) return NoBlockPassed(outcomes, grid.blocks.size(), shown, params, context);
  return CheckOccupancy(scene_map, model_map, outcomes[best], params, context, result);
}

}  // namespace

std::vector<std::string> ThesisMethodNames() {
  std::vector<std::string> names;
  for (const MethodSpec& spec : kMethods) names.emplace_back(spec.name);
  return names;
}

AlignResult RunThesisPipeline(std::string_view method, const ThesisMap& scene,
                              const ThesisMap& model, const ThesisParams& params,
                              const PipelineContext& context) {
  const auto start = std::chrono::steady_clock::now();
  AlignResult result;
  result.method = std::string(method);
  const std::optional<MethodSpec> spec = FindMethod(method);
  StageOutcome refusal = spec ? RunStages(*spec, scene, model, params, context, &result)
                              : Refusal{AlignReason::kInvalidInput,
                                        "unknown thesis method '" + std::string(method) + "'"};
  FinishRun(std::move(refusal), context, &result);
  result.total_seconds = Seconds(start);
  return result;
}

}  // namespace atlas::alignment
