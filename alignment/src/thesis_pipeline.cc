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
#include <map>
#include <optional>
#include <string>

#include "atlas/alignment/octree_cloud.h"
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

// Our addition to 8.5.10 (ThesisScoreParams::occupancy_check): the default pipeline's
// occupancy verification of the selected pose. `*_occupied` are the occupied voxel centres the
// pipeline started from. Returns why the pose is refused (empty: it passes).
std::string OccupancyRefusal(const octomap::OcTree& scene_tree,
                             const std::vector<Eigen::Vector3f>& scene_occupied,
                             const octomap::OcTree& model_tree,
                             const std::vector<Eigen::Vector3f>& model_occupied,
                             const Eigen::Isometry3d& T_scene_model, const VerifyParams& params,
                             std::map<std::string, double>* scores) {
  const VerifyData scene = MakeVerifyData(scene_tree, scene_occupied, params);
  const VerifyData model = MakeVerifyData(model_tree, model_occupied, params);
  const Verification v =
      OccupancyVerifier(params).Verify(scene.view(), model.view(), T_scene_model);
  v.ExportScores(scores);
  return v.failure;
}

}  // namespace

std::vector<std::string> ThesisMethodNames() {
  std::vector<std::string> names;
  for (const MethodSpec& spec : kMethods) names.emplace_back(spec.name);
  return names;
}

AlignResult RunThesisPipeline(std::string_view method, const octomap::OcTree& scene_tree,
                              const octomap::OcTree& model_tree, const ThesisParams& params,
                              const PipelineContext& context) {
  const auto start = std::chrono::steady_clock::now();
  AlignResult result;
  result.method = std::string(method);
  const std::optional<MethodSpec> spec = FindMethod(method);
  auto finish = [&](std::string reason) {
    result.reason = std::move(reason);
    result.success = result.reason.empty();
    result.total_seconds = Seconds(start);
    return result;
  };
  if (!spec) return finish("unknown thesis method '" + std::string(method) + "'");
  const int threads = std::max(1, context.threads());

  // 1. Occupied voxel centres with their occupancy probabilities.
  context.Report("octree_to_cloud", 0.0);
  StageCloud scene_raw, model_raw;
  {
    StageTimer timer(result, "octree_to_cloud");
    scene_raw = FromOccupancyCloud(OctreeToCloud(scene_tree));
    model_raw = FromOccupancyCloud(OctreeToCloud(model_tree));
  }
  if (scene_raw.size() < 3 || model_raw.size() < 3) return finish("a map has no occupied voxels");
  if (context.OutOfTime()) return finish("out of time after octree_to_cloud");

  // 2. Preprocessing (8.5.1).
  context.Report("preprocess", 0.05);
  PreprocessResult scene_pre, model_pre;
  {
    StageTimer timer(result, "preprocess");
    scene_pre = Preprocess(scene_raw, params.preprocess, threads);
    model_pre = Preprocess(model_raw, params.preprocess, threads);
  }
  const StageCloud& scene = scene_pre.cloud;
  const StageCloud& model = model_pre.cloud;
  result.scores["scene_points"] = static_cast<double>(scene.size());
  result.scores["model_points"] = static_cast<double>(model.size());
  result.scores["scene_floor_found"] = scene_pre.floor.found ? 1.0 : 0.0;
  result.scores["model_floor_found"] = model_pre.floor.found ? 1.0 : 0.0;
  if (scene.size() < 3 || model.size() < 3) return finish("too few points after preprocessing");
  if (context.OutOfTime()) return finish("out of time after preprocess");

  // 3. Scene keypoints and descriptors, once for all blocks.
  context.Report("scene_features", 0.15);
  Descriptors scene_descriptors;
  {
    StageTimer timer(result, "scene_features");
    const StageCloud keypoints = DetectKeypoints(spec->keypoints, scene, params.keypoints, threads);
    scene_descriptors =
        ComputeDescriptors(spec->descriptors, keypoints, scene, params.descriptors, threads);
  }
  result.scores["scene_keypoints"] = static_cast<double>(scene_descriptors.size());
  if (scene_descriptors.size() < 3) return finish("too few scene keypoints with descriptors");
  if (context.OutOfTime()) return finish("out of time after scene_features");

  const NearestIndex scene_index(scene.points);
  const Box scene_bounds = CloudBounds(scene);
  const double resolution = EffectiveResolution(model);
  const double descriptor_radius =
      DescriptorRadius(spec->descriptors, params.descriptors, resolution);
  const double max_range =
      ScoreMaxRange(params.scores, LocalMaxCorrespondence(params, spec->local));

  // 4. Model blocks (8.5.2).
  const double overlap = params.blocks.overlap > 0.0 ? params.blocks.overlap : descriptor_radius;
  BlockGrid grid = MakeBlockGrid(CloudBounds(model), params.blocks, overlap);
  if (params.blocks.max_blocks > 0 &&
      grid.blocks.size() > static_cast<size_t>(params.blocks.max_blocks)) {
    grid.blocks.resize(params.blocks.max_blocks);
  }
  result.scores["blocks_total"] = static_cast<double>(grid.blocks.size());
  const int block_threads = params.blocks.threads > 0 ? params.blocks.threads : threads;
  // Inner stages use the threads the block level does not.
  const int inner_threads = std::max(1, threads / std::max(1, block_threads));

  // Order of the first block that passed so far: a block after it is dropped by RunBlocks
  // anyway, so its remaining stages are skipped (same result, less waiting at the join).
  std::atomic<int> first_passed{INT_MAX};
  auto superseded = [&](int order) {
    return params.blocks.early_stop && order > first_passed.load();
  };
  auto work = [&](const ModelBlock& block, int order) {
    BlockHypothesis h;
    if (superseded(order)) {
      h.reason = "superseded";
      return h;
    }
    const StageCloud extended = CropCloud(model, block.extended);
    const std::vector<int> core_indices = IndicesInBox(model, block.core);
    if (core_indices.size() < static_cast<size_t>(params.blocks.min_points)) {
      h.reason = "too few points";
      return h;
    }
    // Keypoints on the grown block: at our 5-10 cm resolutions a 3 x 3 m core alone seldom
    // holds the 40 ISS keypoints the research code asked for (at 2 cm it had 16 times more
    // points per square metre); the overlap also gives descriptors their support.
    auto t0 = std::chrono::steady_clock::now();
    const StageCloud keypoints =
        DetectKeypoints(spec->keypoints, extended, params.keypoints, inner_threads);
    h.seconds_keypoints = Seconds(t0);
    h.keypoints = static_cast<int>(keypoints.size());
    if (h.keypoints < params.blocks.min_keypoints) {
      h.reason = "too few keypoints";
      return h;
    }
    t0 = std::chrono::steady_clock::now();
    const Descriptors descriptors = ComputeDescriptors(spec->descriptors, keypoints, extended,
                                                       params.descriptors, inner_threads);
    h.seconds_descriptors = Seconds(t0);
    if (descriptors.size() < static_cast<size_t>(std::max(3, params.sac_ia.num_samples))) {
      h.reason = "too few descriptors";
      return h;
    }
    if (context.OutOfTime()) {
      h.reason = "out of time";
      return h;
    }
    if (superseded(order)) {
      h.reason = "superseded";
      return h;
    }
    h.evaluated = true;
    t0 = std::chrono::steady_clock::now();
    const RegistrationResult global =
        spec->global == Global::kSacIa
            ? RunSacIa(descriptors, scene_descriptors, params.sac_ia,
                       /*seed=*/static_cast<uint32_t>(block.index) * 2654435761u + 1u)
            : RunGcc(descriptors, scene_descriptors, params.gcc);
    h.seconds_global = Seconds(t0);
    h.global_fitness = global.fitness;
    h.global_inliers = global.inliers;
    if (!global.converged) {
      h.reason = global.reason;
      return h;
    }
    if (superseded(order)) {
      h.reason = "superseded";
      return h;
    }
    t0 = std::chrono::steady_clock::now();
    RegistrationResult local;
    switch (spec->local) {
      case Local::kIcp:
        local = RefineIcp(extended, scene, global.T_target_source, params.icp);
        break;
      case Local::kOicp:
        local = RefineOccupancyIcp(extended, scene, global.T_target_source, params.oicp);
        break;
      case Local::kNdt:
        local = RefineNdt(extended, scene, global.T_target_source, params.ndt);
        break;
    }
    h.seconds_local = Seconds(t0);
    h.local_fitness = local.fitness;
    h.T_scene_model = local.converged ? local.T_target_source : global.T_target_source;
    t0 = std::chrono::steady_clock::now();
    h.scores =
        ComputeFitnessScores(extended, h.T_scene_model, scene_index, scene_bounds, max_range);
    h.seconds_scores = Seconds(t0);
    h.passed = PassesValidation(h.scores, params.scores);
    if (h.passed) {
      int current = first_passed.load();
      while (order < current && !first_passed.compare_exchange_weak(current, order)) {
      }
    }
    if (!h.passed) {
      h.reason = Format("rejected: f_s1 %.4f, inlier fraction %.3f", h.scores.f_s1,
                        h.scores.InlierFraction());
    }
    context.Report("blocks", 0.2 + 0.75 * (order + 1.0) / std::max<size_t>(1, grid.blocks.size()));
    return h;
  };

  context.Report("blocks", 0.2);
  std::vector<BlockHypothesis> outcomes;
  {
    StageTimer timer(result, "blocks");
    outcomes = RunBlocks(grid.blocks, block_threads, params.blocks.early_stop, work,
                         [&context]() { return context.OutOfTime(); });
  }
  // Per-stage time summed over blocks (thread time, may exceed the blocks' wall time).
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
  result.stage_seconds.emplace_back("blocks.keypoints", sums[0]);
  result.stage_seconds.emplace_back("blocks.descriptors", sums[1]);
  result.stage_seconds.emplace_back(spec->global == Global::kSacIa ? "blocks.sac_ia" : "blocks.gcc",
                                    sums[2]);
  result.stage_seconds.emplace_back(spec->local == Local::kIcp    ? "blocks.icp"
                                    : spec->local == Local::kOicp ? "blocks.oicp"
                                                                  : "blocks.ndt",
                                    sums[3]);
  result.stage_seconds.emplace_back("blocks.scores", sums[4]);
  result.scores["blocks_tried"] = static_cast<double>(outcomes.size());
  result.scores["blocks_evaluated"] = evaluated;
  result.scores["blocks_passed"] = passed;

  // 5. Best hypothesis over all blocks (8.5.10).
  const int best = SelectBestHypothesis(outcomes);
  const int shown = best >= 0 ? best : SelectClosestHypothesis(outcomes);
  if (shown >= 0) {
    const BlockHypothesis& h = outcomes[shown];
    result.T_scene_model = h.T_scene_model.cast<double>();
    result.scores["f_s"] = h.scores.f_s;
    result.scores["f_s1"] = h.scores.f_s1;
    result.scores["f_s2"] = h.scores.f_s2;
    result.scores["fitness"] = h.local_fitness;
    result.scores["global_fitness"] = h.global_fitness;
    result.scores["global_inliers"] = h.global_inliers;
    result.scores["inliers"] = h.scores.correspondences;
    result.scores["block_points"] = h.scores.model_points;
    result.scores["overlap_points"] = h.scores.overlap_points;
    result.scores["block_index"] = h.block_index;
    result.scores["block_order"] = h.order;
    // The same scores over the whole model, for comparison across methods.
    StageTimer timer(result, "model_scores");
    const FitnessScores whole =
        ComputeFitnessScores(model, h.T_scene_model, scene_index, scene_bounds, max_range);
    result.scores["model_f_s"] = whole.f_s;
    result.scores["model_f_s1"] = whole.f_s1;
    result.scores["model_f_s2"] = whole.f_s2;
    result.scores["model_inlier_fraction"] = whole.InlierFraction();
  }
  if (best >= 0 && params.scores.occupancy_check) {
    context.Report("occupancy_verify", 0.95);
    std::string refusal;
    {
      StageTimer timer(result, "occupancy_verify");
      refusal =
          OccupancyRefusal(scene_tree, scene_raw.points, model_tree, model_raw.points,
                           Eigen::Isometry3d(result.T_scene_model), params.verify, &result.scores);
    }
    if (!refusal.empty()) {
      return finish(Format("block %.0f passed f_s validation but occupancy verification refused "
                           "its pose: ",
                           outcomes[best].block_index) +
                    refusal);
    }
  }
  context.Report("done", 1.0);
  if (best >= 0) return finish("");
  if (grid.blocks.empty()) return finish("the model gave no blocks");
  if (context.OutOfTime() && evaluated < static_cast<int>(grid.blocks.size())) {
    return finish(
        Format("out of time after %.0f evaluated blocks; none passed validation", evaluated));
  }
  if (evaluated == 0) {
    return finish("no block had enough points and keypoints (min " +
                  std::to_string(params.blocks.min_points) + " points, " +
                  std::to_string(params.blocks.min_keypoints) + " keypoints)");
  }
  if (shown >= 0) {
    return finish(Format("no block passed validation; best f_s1 %.4f m^2 (threshold %.4f)",
                         outcomes[shown].scores.f_s1, params.scores.fs1_max));
  }
  return finish("no block gave a hypothesis");
}

}  // namespace atlas::alignment
