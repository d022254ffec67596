#include "default_pipeline.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "atlas/alignment/frames.h"
#include "gravity_leveling.h"
#include "height_search.h"
#include "map_cloud.h"
#include "occupancy_verifier.h"
#include "point_to_plane_icp.h"
#include "yaw_search.h"

namespace atlas::alignment {
namespace {

// Everything the pipeline derives from one map. Built once per map per Align() call.
struct PreparedMap {
  double resolution = 0.0;
  double working_resolution = 0.0;
  std::vector<Eigen::Vector3f> points;        // working cloud, map frame
  std::vector<Eigen::Vector3f> normals;       // of points
  std::vector<Eigen::Vector3f> free_samples;  // map frame
  VerifyData verify;  // grid + sample of the full-resolution occupied voxels, map frame
  LevelingResult leveling;
  // Leveled copies (frame "level": map rotated by leveling.R_level_map).
  std::vector<Eigen::Vector3f> points_level, normals_level, free_level, verify_level;
};

void Prepare(const octomap::OcTree& tree, const YawSearchParams& params, int threads,
             PreparedMap* map) {
  map->resolution = tree.getResolution();
  // A whole multiple of the map resolution: 8 cm voxels binned into 10 cm cells alias into an
  // uneven pattern that spoils the normals.
  map->working_resolution =
      map->resolution *
      std::max(1.0, std::round(params.cloud.working_resolution / map->resolution));
  std::vector<Eigen::Vector3f> full = OccupiedVoxelCentres(tree);
  map->points = VoxelDownsample(full, map->working_resolution);
  map->verify = MakeVerifyData(tree, full, params.verify);
  full.clear();
  full.shrink_to_fit();
  map->normals =
      EstimateNormals(map->points, params.cloud.normal_radius_cells * map->working_resolution,
                      params.cloud.min_normal_neighbours, threads);
  map->free_samples = FreeSamples(tree, std::max(params.search.cell, map->working_resolution));
  map->leveling = GravityLeveler(params.level).Estimate(map->normals);
  const Eigen::Matrix3f R = map->leveling.R_level_map.cast<float>();
  auto rotate = [&R](const std::vector<Eigen::Vector3f>& in) {
    std::vector<Eigen::Vector3f> out(in.size());
    for (size_t i = 0; i < in.size(); ++i) out[i] = R * in[i];
    return out;
  };
  map->points_level = rotate(map->points);
  map->normals_level = rotate(map->normals);
  map->free_level = rotate(map->free_samples);
  map->verify_level = rotate(map->verify.sample);
}

struct Candidate {
  YawHypothesis peak;
  int rank = 0;
  double dz = 0.0;
  IcpResult icp;
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  // original map frames
  Verification verification;
  bool evaluated = false;
};

Eigen::Isometry3d Compose(const PreparedMap& scene, const PreparedMap& model,
                          const Eigen::Isometry3d& T_ls_lm) {
  Eigen::Isometry3d R_ls(scene.leveling.R_level_map);
  Eigen::Isometry3d R_lm(model.leveling.R_level_map);
  return R_ls.inverse() * T_ls_lm * R_lm;
}

// Two poses are the same hypothesis when they differ by little rotation and put the model's
// centroid at nearly the same place. Measured at the frame origin instead, a few tenths of a
// degree of tilt on a map 200 m from its origin would make the same overlap "distinct".
double CentroidDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                        const Eigen::Vector3d& model_centroid) {
  return (a * model_centroid - b * model_centroid).norm();
}

bool SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
              const Eigen::Vector3d& model_centroid, const VerifyParams& p) {
  return RotationErrorDeg(a, b) < p.distinct_rotation_deg &&
         CentroidDistance(a, b, model_centroid) < p.distinct_translation;
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p.cast<double>();
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

}  // namespace

AlignResult RunDefaultPipeline(const octomap::OcTree& scene_tree, const octomap::OcTree& model_tree,
                               const YawSearchParams& params, const PipelineContext& context) {
  AlignResult result;
  result.method = "default";
  const int threads = std::max(1, context.threads());
  auto out_of_time = [&](const char* where) {
    result.success = false;
    result.reason = std::string("time budget exhausted during ") + where;
    return result;
  };

  // 1-2. prepare + level (the maps in parallel when there are two threads).
  PreparedMap scene, model;
  {
    context.Report("prepare", 0.0);
    StageTimer timer(result, "prepare");
    if (threads >= 2) {
      std::thread worker([&] { Prepare(model_tree, params, threads / 2, &model); });
      Prepare(scene_tree, params, threads - threads / 2, &scene);
      worker.join();
    } else {
      Prepare(scene_tree, params, 1, &scene);
      Prepare(model_tree, params, 1, &model);
    }
  }
  result.scores["tilt_scene_deg"] = scene.leveling.tilt_deg;
  result.scores["tilt_model_deg"] = model.leveling.tilt_deg;
  result.scores["occupied_scene"] = static_cast<double>(scene.verify.occupied_total);
  result.scores["occupied_model"] = static_cast<double>(model.verify.occupied_total);
  constexpr size_t kMinPoints = 50;
  if (scene.points.size() < kMinPoints || model.points.size() < kMinPoints) {
    result.reason = "too few occupied voxels to align (scene " +
                    std::to_string(scene.verify.occupied_total) + ", model " +
                    std::to_string(model.verify.occupied_total) + ")";
    return result;
  }
  if (context.OutOfTime()) return out_of_time("prepare");

  // 3. yaw + x-y search.
  context.Report("yaw_search", 0.2);
  std::vector<YawHypothesis> peaks;
  YawSearchStats search_stats;
  {
    StageTimer timer(result, "yaw_search");
    LeveledMap s{&scene.points_level, &scene.normals_level, &scene.free_level,
                 std::max(params.search.cell, scene.working_resolution), scene.working_resolution};
    LeveledMap m{&model.points_level, &model.normals_level, &model.free_level,
                 std::max(params.search.cell, model.working_resolution), model.working_resolution};
    peaks = YawSearcher(params.search)
                .Search(
                    s, m, threads, [&] { return !context.OutOfTime(); }, &search_stats);
  }
  result.scores["yaw_steps"] = search_stats.yaw_steps;
  result.scores["search_cell"] = search_stats.cell;
  if (search_stats.stopped_early && peaks.empty()) return out_of_time("yaw_search");
  if (peaks.empty()) {
    result.reason = "yaw search found no hypothesis (no wall structure in one of the maps)";
    return result;
  }
  result.scores["hypotheses"] = static_cast<double>(peaks.size());

  // 4. height per peak: each yaw peak becomes one candidate per height peak.
  context.Report("height", 0.5);
  std::vector<Candidate> candidates;
  {
    StageTimer timer(result, "height");
    const HeightSearcher heights(scene.points_level, scene.normals_level, scene.working_resolution,
                                 params.height);
    for (size_t i = 0; i < peaks.size(); ++i) {
      for (const HeightPeak& h : heights.Search(model.points_level, model.normals_level,
                                                peaks[i].yaw, peaks[i].translation)) {
        Candidate c;
        c.peak = peaks[i];
        c.rank = static_cast<int>(i);
        c.dz = h.dz;
        candidates.push_back(std::move(c));
      }
    }
  }
  result.scores["candidates"] = static_cast<double>(candidates.size());
  if (candidates.empty()) {
    result.reason = "no yaw hypothesis puts the model over a scene column (no height found)";
    return result;
  }
  if (context.OutOfTime()) return out_of_time("height");

  // 5-6. ICP and verification per candidate, in parallel over candidates.
  context.Report("icp", 0.6);
  const OccupancyVerifier verifier(params.verify);
  const VerifyMap scene_v = scene.verify.view();
  const VerifyMap model_v = model.verify.view();
  {
    StageTimer timer(result, "icp_verify");
    const PointToPlaneIcp icp(params.icp, scene.points_level, scene.normals_level,
                              scene.working_resolution);
    const int64_t n = static_cast<int64_t>(candidates.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int64_t i = 0; i < n; ++i) {
      if (context.OutOfTime()) continue;
      Candidate& c = candidates[i];
      Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
      initial.linear() = Eigen::AngleAxisd(c.peak.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      initial.translation() = Eigen::Vector3d(c.peak.translation.x(), c.peak.translation.y(), c.dz);
      c.icp = icp.Align(model.points_level, initial);
      if (!c.icp.ok) c.icp.T_target_source = initial;  // verify the unrefined peak instead
      c.T_scene_model = Compose(scene, model, c.icp.T_target_source);
      c.verification = verifier.Verify(scene_v, model_v, c.T_scene_model);
      c.evaluated = true;
    }
  }
  std::vector<const Candidate*> evaluated;
  for (const auto& c : candidates) {
    if (c.evaluated) evaluated.push_back(&c);
  }
  if (evaluated.empty()) return out_of_time("icp_verify");

  // Decision: the best passing hypothesis, which must beat the second distinct passing one.
  std::vector<const Candidate*> passing;
  for (const Candidate* c : evaluated) {
    if (c->verification.passes) passing.push_back(c);
  }
  auto by_score = [](const Candidate* a, const Candidate* b) {
    return a->verification.score > b->verification.score;
  };
  std::sort(passing.begin(), passing.end(), by_score);
  std::sort(evaluated.begin(), evaluated.end(), by_score);
  result.scores["passing_hypotheses"] = static_cast<double>(passing.size());
  const bool all_evaluated = evaluated.size() == candidates.size();
  if (passing.empty()) {
    const Candidate& best = *evaluated.front();
    best.verification.ExportScores(&result.scores);
    result.T_scene_model = best.T_scene_model.matrix();
    std::ostringstream why;
    why << (all_evaluated ? "" : "time budget exhausted; ")
        << "no hypothesis passed occupancy verification (" << evaluated.size()
        << " tried); best: " << best.verification.failure;
    result.reason = why.str();
    return result;
  }
  const Candidate& best = *passing.front();
  const Eigen::Vector3d model_centroid = Centroid(model.points);
  const Candidate* second = nullptr;
  for (size_t i = 1; i < passing.size(); ++i) {
    if (!SamePose(passing[i]->T_scene_model, best.T_scene_model, model_centroid, params.verify)) {
      second = passing[i];
      break;
    }
  }
  result.scores["second_score"] = second != nullptr ? second->verification.score : 0.0;
  result.scores["yaw_rank"] = best.rank;
  result.scores["icp_rms"] = best.icp.rms;
  if (second != nullptr &&
      second->verification.score > (1.0 - params.verify.margin) * best.verification.score) {
    best.verification.ExportScores(&result.scores);
    result.T_scene_model = best.T_scene_model.matrix();
    std::ostringstream why;
    why.precision(3);
    why << "ambiguous: two distinct poses pass verification (scores " << best.verification.score
        << " and " << second->verification.score << ", "
        << RotationErrorDeg(best.T_scene_model, second->T_scene_model) << " deg / "
        << CentroidDistance(best.T_scene_model, second->T_scene_model, model_centroid)
        << " m apart at the model centroid; margin " << params.verify.margin << ")";
    result.reason = why.str();
    return result;
  }

  // 7. Final refinement with full-resolution model points; kept only if it still passes.
  Eigen::Isometry3d T_final = best.T_scene_model;
  Verification v_final = best.verification;
  Eigen::Matrix3d information = best.icp.translation_information;
  Eigen::Isometry3d T_level_final = best.icp.T_target_source;
  if (params.icp.final_full_resolution && !context.OutOfTime()) {
    context.Report("refine", 0.9);
    StageTimer timer(result, "refine");
    const PointToPlaneIcp icp(params.icp, scene.points_level, scene.normals_level,
                              scene.working_resolution);
    const IcpResult fine = icp.RefineFine(model.verify_level, best.icp.T_target_source);
    if (fine.ok) {
      const Eigen::Isometry3d T = Compose(scene, model, fine.T_target_source);
      const Verification v = verifier.Verify(scene_v, model_v, T);
      if (v.passes && SamePose(T, T_final, model_centroid, params.verify)) {
        T_final = T;
        v_final = v;
        information = fine.translation_information;
        T_level_final = fine.T_target_source;
        result.scores["icp_rms"] = fine.rms;
      }
    }
  }
  v_final.ExportScores(&result.scores);
  result.T_scene_model = T_final.matrix();

  // 8. Pinned-pose check: occupancy agreement cannot tell a slide along a wall from the truth
  // when nothing in the overlap faces that direction, so the surfaces ICP matched must constrain
  // every translation direction. Eigenvalues ascending; the information is in the scene's
  // leveled frame.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(information);
  const double largest = eig.eigenvalues()(2);
  const double ratio = largest > 0 ? std::max(0.0, eig.eigenvalues()(0)) / largest : 0.0;
  result.scores["constraint_ratio"] = ratio;
  if (ratio < params.verify.min_constraint_ratio) {
    const Eigen::Vector3d weak = scene.leveling.R_level_map.transpose() * eig.eigenvectors().col(0);
    std::ostringstream why;
    why.precision(2);
    why << "pose not constrained along (" << weak.x() << ", " << weak.y() << ", " << weak.z()
        << ") of the scene frame: translational constraint ratio " << ratio << " < "
        << params.verify.min_constraint_ratio << " (the overlap may slide along its surfaces)";
    result.reason = why.str();
    return result;
  }
  // Shifted re-verification: the accepted pose must be a sharp occupancy optimum along every
  // principal direction of the information (both signs), or a neighbouring pose explains the
  // data as well and the merge could be off by a slide.
  if (params.verify.shift_cells > 0 && v_final.score > 0) {
    const double step = params.verify.shift_cells * scene.working_resolution;
    double weakest_drop = 1.0;
    int weakest_axis = 0;
    for (int axis = 0; axis < 3; ++axis) {
      double best_shifted = -1e9;
      for (double sign : {-1.0, 1.0}) {
        Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
        shift.translation() = sign * step * eig.eigenvectors().col(axis);
        const Verification v =
            verifier.Verify(scene_v, model_v, Compose(scene, model, shift * T_level_final));
        best_shifted = std::max(best_shifted, v.score);
      }
      const double drop = 1.0 - best_shifted / v_final.score;
      if (drop < weakest_drop) {
        weakest_drop = drop;
        weakest_axis = axis;
      }
    }
    result.scores["shift_score_drop"] = weakest_drop;
    if (weakest_drop < params.verify.min_shift_drop) {
      const Eigen::Vector3d weak =
          scene.leveling.R_level_map.transpose() * eig.eigenvectors().col(weakest_axis);
      std::ostringstream why;
      why.precision(2);
      why << "pose not constrained along (" << weak.x() << ", " << weak.y() << ", " << weak.z()
          << ") of the scene frame: the pose shifted " << step << " m along it loses only "
          << weakest_drop * 100 << "% of the occupancy score (a loss of at least "
          << params.verify.min_shift_drop * 100 << "% is required)";
      result.reason = why.str();
      return result;
    }
  }
  result.success = true;
  context.Report("done", 1.0);
  return result;
}

}  // namespace atlas::alignment
