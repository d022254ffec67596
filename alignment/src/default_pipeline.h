// The default pipeline ("default", alias "yaw-search") for gravity-aligned maps of ground robots,
// on maps prepared once by PrepareYawMap (working cloud, PCA normals, free samples, occupancy
// grid for verification, leveling: up vector from the normals, no floor needed):
//
//   yaw_search  exhaustive yaw (full circle, or the prior's window) x all x-y shifts by FFT
//               correlation of wall and free-space images; top-k distinct peaks
//   height      1D search of the height offset per peak
//   icp_verify  point-to-plane ICP per candidate in 3D (frees the residual roll / pitch /
//               height), then occupancy agreement / conflict in both directions on the
//               full-resolution grids; the best passing candidate must beat the second distinct
//               passing one by a margin
//   refine      a last ICP level with full-resolution model points for the accepted pose, then
//               the pinned-pose checks (constraint ratio, shifted re-verification)
//
// RefineDefault skips the search: ICP from the given guess, then the same verification and
// checks, and a refusal when the pose moved farther from the guess than params.refine allows.
//
// Scores: those of Verification::ExportScores plus "occupied_scene", "occupied_model",
// "tilt_scene_deg", "tilt_model_deg", "icp_rms" (m), "constraint_ratio", "shift_score_drop";
// the search adds "yaw_steps", "search_cell" (m), "hypotheses", "candidates",
// "passing_hypotheses", "second_score", "yaw_rank" (rank of the accepted hypothesis's
// correlation peak, 0 = top); the refinement adds "guess_rotation_deg", "guess_translation" (m,
// at the model centroid).
//
// Thread safety: both functions are safe to call concurrently (no shared state).
#pragma once

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/frames.h"
#include "atlas/alignment/yaw_search_params.h"
#include "pipeline.h"
#include "yaw_map.h"

namespace atlas::alignment {

inline constexpr char kDefaultMethodAlias[] = "yaw-search";

// The scene should be the smaller map (the facade sees to it). Returns T_scene_model. `prior`
// (may be null) is in the same terms: T_scene_model of these two maps.
AlignResult RunDefaultPipeline(const YawMap& scene, const YawMap& model,
                               const YawSearchParams& params, const PipelineContext& context,
                               const PosePrior* prior = nullptr);

AlignResult RefineDefault(const YawMap& scene, const YawMap& model,
                          const Transform& T_guess_scene_model, const YawSearchParams& params,
                          const PipelineContext& context);

}  // namespace atlas::alignment
