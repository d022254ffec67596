// RefineDefault: the default pipeline from a given guess instead of the global search.
#include <sstream>

#include "default_pipeline.h"
#include "default_stages.h"

namespace atlas::alignment {
namespace {

StageOutcome CheckDistanceFromGuess(const DefaultPair& pair, const Eigen::Isometry3d& guess,
                                    const Eigen::Isometry3d& T, AlignResult* result) {
  const double rotation = RotationErrorDeg(T, guess);
  const double translation = pair.CentroidDistance(T, guess);
  result->scores["guess_rotation_deg"] = rotation;
  result->scores["guess_translation"] = translation;
  const RefineParams& limit = pair.params().refine;
  if (rotation <= limit.max_rotation_deg && translation <= limit.max_translation) {
    return std::nullopt;
  }
  std::ostringstream why;
  why.precision(3);
  why << "refinement moved the pose " << rotation << " deg / " << translation
      << " m from the guess at the model centroid (at most " << limit.max_rotation_deg << " deg / "
      << limit.max_translation << " m allowed)";
  return Refusal{AlignReason::kRefinementDiverged, why.str()};
}

StageOutcome RefineFromGuess(const DefaultPair& pair, const Eigen::Isometry3d& guess,
                             AlignResult* result) {
  if (StageOutcome r = pair.context().StopRefusal("prepare")) return r;
  pair.context().Report("icp", 0.1);
  Candidate c;
  {
    StageTimer timer(*result, "icp_verify");
    pair.RefineAndVerify(pair.ToLevel(guess), &c);
  }
  if (!c.evaluated) return pair.context().StopRefusal("icp_verify");
  result->T_scene_model = c.T_scene_model.matrix();
  result->scores["icp_rms"] = c.icp.rms;
  if (StageOutcome r = CheckDistanceFromGuess(pair, guess, c.T_scene_model, result)) return r;
  c.verification.ExportScores(&result->scores);
  result->verification_score = c.verification.score;
  if (!c.icp.ok) {
    return Refusal{AlignReason::kNoOverlap,
                   "too few ICP correspondences near the guess: the maps do not overlap there"};
  }
  if (!c.verification.passes) {
    return Refusal{AlignReason::kNoOverlap,
                   "the refined guess failed occupancy verification: " + c.verification.failure};
  }
  if (StageOutcome r = AcceptPose(pair, c, result)) return r;
  return CheckDistanceFromGuess(pair, guess, Eigen::Isometry3d(result->T_scene_model), result);
}

}  // namespace

AlignResult RefineDefault(const YawMap& scene, const YawMap& model,
                          const Transform& T_guess_scene_model, const YawSearchParams& params,
                          const PipelineContext& context) {
  AlignResult result;
  result.method = "default";
  const DefaultPair pair(scene, model, params, context);
  StageOutcome refusal = CheckPointCounts(scene, model, &result);
  if (!refusal) refusal = RefineFromGuess(pair, T_guess_scene_model, &result);
  FinishRun(std::move(refusal), context, &result);
  return result;
}

}  // namespace atlas::alignment
