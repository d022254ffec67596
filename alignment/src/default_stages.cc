#include "default_stages.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "atlas/alignment/frames.h"

namespace atlas::alignment {

DefaultPair::DefaultPair(const YawMap& scene, const YawMap& model, const YawSearchParams& params,
                         const PipelineContext& context)
    : scene_(scene),
      model_(model),
      params_(params),
      context_(context),
      distinct_translation_(std::max(params.verify.distinct_translation,
                                     params.verify.distinct_translation_voxels *
                                         std::max(scene.resolution, model.resolution))),
      verifier_(params.verify),
      scene_v_(scene.verify.view()),
      model_v_(model.verify.view()),
      icp_(params.icp, scene.points_level, scene.normals_level, scene.working_resolution),
      model_sampled_(icp_.SampleSource(model.points_level)) {}

Eigen::Isometry3d DefaultPair::FromLevel(const Eigen::Isometry3d& T_ls_lm) const {
  const Eigen::Isometry3d R_ls(scene_.leveling.R_level_map);
  const Eigen::Isometry3d R_lm(model_.leveling.R_level_map);
  return R_ls.inverse() * T_ls_lm * R_lm;
}

Eigen::Isometry3d DefaultPair::ToLevel(const Eigen::Isometry3d& T_scene_model) const {
  const Eigen::Isometry3d R_ls(scene_.leveling.R_level_map);
  const Eigen::Isometry3d R_lm(model_.leveling.R_level_map);
  return R_ls * T_scene_model * R_lm.inverse();
}

Verification DefaultPair::Verify(const Eigen::Isometry3d& T_scene_model) const {
  return verifier_.Verify(scene_v_, model_v_, T_scene_model);
}

void DefaultPair::RefineAndVerify(const Eigen::Isometry3d& T_ls_lm, Candidate* c) const {
  const IcpResult coarse = icp_.AlignCoarse(model_sampled_, T_ls_lm, ShouldStop());
  if (coarse.ok && SkipsFinestLevel(coarse, c)) return;
  c->icp = coarse.ok ? icp_.AlignFinest(model_sampled_, coarse, ShouldStop()) : coarse;
  if (c->icp.stopped) return;                        // evaluated stays false
  if (!c->icp.ok) c->icp.T_target_source = T_ls_lm;  // verify the unrefined pose instead
  c->T_scene_model = FromLevel(c->icp.T_target_source);
  c->verification = Verify(c->T_scene_model);
  c->evaluated = true;
}

// Wrong hypotheses spend most of their ICP time at the finest level, with the most points and
// the most iterations. One that fails verification with a low score after the coarse levels is
// judged there: the finest level moves a pose by centimetres and cannot make it pass.
bool DefaultPair::SkipsFinestLevel(const IcpResult& coarse, Candidate* c) const {
  if (!params_.icp.skip_finest || icp_.levels() < 2) return false;
  const Eigen::Isometry3d T = FromLevel(coarse.T_target_source);
  Verification v = Verify(T);
  if (v.passes || v.score > params_.icp.skip_finest_max_score) return false;
  c->icp = coarse;
  c->T_scene_model = T;
  c->verification = std::move(v);
  c->evaluated = true;
  c->finest_skipped = true;
  return true;
}

double DefaultPair::CentroidDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
  return (a * model_.centroid - b * model_.centroid).norm();
}

bool DefaultPair::SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
  return RotationErrorDeg(a, b) < params_.verify.distinct_rotation_deg &&
         CentroidDistance(a, b) < distinct_translation_;
}

namespace {

constexpr size_t kMinPoints = 50;

}  // namespace

StageOutcome CheckPointCounts(const YawMap& scene, const YawMap& model, AlignResult* result) {
  result->scores["tilt_scene_deg"] = scene.leveling.tilt_deg;
  result->scores["tilt_model_deg"] = model.leveling.tilt_deg;
  result->scores["occupied_scene"] = static_cast<double>(scene.verify.occupied_total);
  result->scores["occupied_model"] = static_cast<double>(model.verify.occupied_total);
  if (scene.points.size() >= kMinPoints && model.points.size() >= kMinPoints) return std::nullopt;
  return Refusal{AlignReason::kTooFewPoints, "too few occupied voxels to align (scene " +
                                                 std::to_string(scene.verify.occupied_total) +
                                                 ", model " +
                                                 std::to_string(model.verify.occupied_total) + ")"};
}

namespace {

// The accepted pose as it goes through the last checks.
struct FinalPose {
  Eigen::Isometry3d T_scene_model;
  Eigen::Isometry3d T_level;  // the same between the leveled frames
  Verification verification;
  Eigen::Matrix3d translation_information;  // of the ICP that produced it, leveled scene frame
  double rms = 0.0;
};

// A last ICP level with full-resolution model points; kept only if it still passes and stays
// the same pose.
void RefineFullResolution(const DefaultPair& pair, AlignResult* result, FinalPose* pose) {
  if (!pair.params().icp.final_full_resolution || pair.context().ShouldStop()) return;
  pair.context().Report("refine", 0.9);
  StageTimer timer(*result, "refine");
  const IcpResult fine =
      pair.icp().RefineFine(pair.model().verify_level, pose->T_level, pair.ShouldStop());
  if (!fine.ok) return;
  const Eigen::Isometry3d T = pair.FromLevel(fine.T_target_source);
  const Verification v = pair.Verify(T);
  if (!v.passes || !pair.SamePose(T, pose->T_scene_model)) return;
  pose->T_scene_model = T;
  pose->T_level = fine.T_target_source;
  pose->verification = v;
  pose->translation_information = fine.translation_information;
  pose->rms = fine.rms;
}

// The 6x6 information in the scene's own frame: the ICP's is over the leveled frames, where
// (omega, t) of the scene frame are R_ls (omega, t); so H_scene = B^T H_level B with
// B = diag(R_ls, R_ls).
Eigen::Matrix<double, 6, 6> PoseInformation(const DefaultPair& pair, const FinalPose& pose) {
  const Eigen::Vector3d pivot_level =
      pose.T_level * (pair.model().leveling.R_level_map * pair.model().centroid);
  // Voxel quantisation: a centre is uniformly off by up to half a voxel along the normal.
  const double min_sigma = pair.scene().resolution / std::sqrt(12.0);
  const Eigen::Matrix<double, 6, 6> H_level =
      pair.icp().Information(pair.model().verify_level, pose.T_level, pivot_level, min_sigma);
  Eigen::Matrix<double, 6, 6> B = Eigen::Matrix<double, 6, 6>::Zero();
  B.topLeftCorner<3, 3>() = pair.scene().leveling.R_level_map;
  B.bottomRightCorner<3, 3>() = pair.scene().leveling.R_level_map;
  const Eigen::Matrix<double, 6, 6> H = B.transpose() * H_level * B;
  return 0.5 * (H + H.transpose());
}

std::string NotConstrainedMessage(const DefaultPair& pair, const Eigen::Vector3d& weak_level,
                                  const std::string& why) {
  const Eigen::Vector3d weak = pair.scene().leveling.R_level_map.transpose() * weak_level;
  std::ostringstream out;
  out.precision(2);
  out << "pose not constrained along (" << weak.x() << ", " << weak.y() << ", " << weak.z()
      << ") of the scene frame: " << why;
  return out.str();
}

// The smallest over the largest eigenvalue of the translational information (ascending).
double ConstraintRatio(const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& eig) {
  const double largest = eig.eigenvalues()(2);
  return largest > 0 ? std::max(0.0, eig.eigenvalues()(0)) / largest : 0.0;
}

// How much of the occupancy score the pose loses, at least, when shifted by +-shift_cells along
// each principal direction of the information; nothing when the check is off.
struct ShiftDrop {
  double drop = 1.0;
  int axis = 0;
};
std::optional<ShiftDrop> WeakestShiftDrop(
    const DefaultPair& pair, const FinalPose& pose,
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& eig) {
  const VerifyParams& p = pair.params().verify;
  const double score = pose.verification.score;
  if (p.shift_cells <= 0 || score <= 0) return std::nullopt;
  const double step = p.shift_cells * pair.scene().working_resolution;
  ShiftDrop weakest;
  for (int axis = 0; axis < 3; ++axis) {
    double best_shifted = -1e9;
    for (double sign : {-1.0, 1.0}) {
      Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
      shift.translation() = sign * step * eig.eigenvectors().col(axis);
      const Verification v = pair.Verify(pair.FromLevel(shift * pose.T_level));
      best_shifted = std::max(best_shifted, v.score);
    }
    const double drop = 1.0 - best_shifted / score;
    if (drop < weakest.drop) weakest = {drop, axis};
  }
  return weakest;
}

// Occupancy agreement cannot tell a slide along a wall from the truth when nothing in the
// overlap faces that direction, so the surfaces ICP matched must constrain every translation
// direction, or the occupancy must fall off clearly around the pose. The information is in the
// scene's leveled frame.
StageOutcome CheckConstraintRatio(const DefaultPair& pair,
                                  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& eig,
                                  const std::optional<ShiftDrop>& shifted, AlignResult* result) {
  const double ratio = ConstraintRatio(eig);
  result->scores["constraint_ratio"] = ratio;
  const VerifyParams& p = pair.params().verify;
  if (ratio >= p.min_constraint_ratio) return std::nullopt;
  if (shifted && shifted->drop >= p.weak_constraint_shift_drop) return std::nullopt;
  std::ostringstream why;
  why.precision(2);
  why << "translational constraint ratio " << ratio << " < " << p.min_constraint_ratio
      << " (the overlap may slide along its surfaces)";
  return Refusal{AlignReason::kUnconstrained,
                 NotConstrainedMessage(pair, eig.eigenvectors().col(0), why.str())};
}

// The accepted pose must be a sharp occupancy optimum along every principal direction of the
// information (both signs), or a neighbouring pose explains the data as well and the merge
// could be off by a slide.
StageOutcome CheckShiftedPoses(const DefaultPair& pair,
                               const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& eig,
                               const std::optional<ShiftDrop>& shifted, AlignResult* result) {
  if (!shifted) return std::nullopt;
  const VerifyParams& p = pair.params().verify;
  result->scores["shift_score_drop"] = shifted->drop;
  if (shifted->drop >= p.min_shift_drop) return std::nullopt;
  std::ostringstream why;
  why.precision(2);
  why << "the pose shifted " << p.shift_cells * pair.scene().working_resolution
      << " m along it loses only " << shifted->drop * 100
      << "% of the occupancy score (a loss of at least " << p.min_shift_drop * 100
      << "% is required)";
  return Refusal{AlignReason::kUnconstrained,
                 NotConstrainedMessage(pair, eig.eigenvectors().col(shifted->axis), why.str())};
}

// A wrong pose can pass the candidates' loose conflict limit on maps of open ground with little
// structure (a 31 deg / 98 m wall pose on a campus pair, 9 % of its voxels in the other map's
// free space); a right one, refined at full resolution, leaves almost no voxel in free space.
StageOutcome CheckAcceptedConflict(const DefaultPair& pair, const Verification& v) {
  const double limit = pair.params().verify.max_accepted_conflict_ratio;
  const double worst = std::max(v.conflict_ratio_model, v.conflict_ratio_scene);
  if (worst <= limit) return std::nullopt;
  std::ostringstream why;
  why.precision(3);
  why << "the best pose puts " << worst * 100 << "% of a map's occupied voxels in the other's "
      << "free space (at most " << limit * 100 << "% for an accepted pose)";
  return Refusal{AlignReason::kNoOverlap, why.str()};
}

}  // namespace

StageOutcome AcceptPose(const DefaultPair& pair, const Candidate& best, AlignResult* result) {
  FinalPose pose{best.T_scene_model, best.icp.T_target_source, best.verification,
                 best.icp.translation_information, best.icp.rms};
  RefineFullResolution(pair, result, &pose);
  result->scores["icp_rms"] = pose.rms;
  pose.verification.ExportScores(&result->scores);
  result->T_scene_model = pose.T_scene_model.matrix();
  result->verification_score = pose.verification.score;
  // The scene is the smaller map.
  result->overlap = pose.verification.overlap_scene;
  result->information = PoseInformation(pair, pose);
  if (StageOutcome refusal = CheckAcceptedConflict(pair, pose.verification)) return refusal;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(pose.translation_information);
  const std::optional<ShiftDrop> shifted = WeakestShiftDrop(pair, pose, eig);
  if (StageOutcome refusal = CheckConstraintRatio(pair, eig, shifted, result)) return refusal;
  return CheckShiftedPoses(pair, eig, shifted, result);
}

}  // namespace atlas::alignment
