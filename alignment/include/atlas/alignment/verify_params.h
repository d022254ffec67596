// Parameters of occupancy verification (shared by the default pipeline, keys "yaw.verify.*",
// and the thesis pipelines' occupancy check, keys "thesis.verify.*"). Value type.
#pragma once

#include "atlas/alignment/param_table.h"

namespace atlas::alignment {

// Occupancy verification on the full-resolution octrees, both directions.
struct VerifyParams {
  int max_points = 60000;            // occupied voxels sampled per direction
  double max_conflict_ratio = 0.10;  // conflict / (agree + conflict), each direction, at most
  // The same for the accepted pose, after the full-resolution refinement: right poses end under
  // 0.01 there (0.03 at most over the benchmark suites), while a hypothesis a few centimetres off
  // on 5 cm maps reaches 0.08 before it, so the tighter limit applies only at the end.
  double max_accepted_conflict_ratio = 0.05;
  double min_overlap_fraction = 0.03;  // agreeing share of each map's sampled voxels, at least
  int min_agree_voxels = 300;          // agreeing voxels (full count estimate), each direction
  double conflict_weight = 3.0;        // score = agree share - weight * conflict share
  double margin = 0.25;                // second distinct passing hypothesis must score below
                                       // (1 - margin) x best
  double distinct_translation = 1.0;   // metres; hypotheses that put the model centroid
                                       // farther apart are distinct
  double distinct_rotation_deg = 5.0;  // degrees
  // The distinct distance is at least this many voxels of the coarser map: on 20 cm outdoor
  // maps, ICP from nearby hypotheses settles up to a metre or two apart on the same overlap.
  double distinct_translation_voxels = 10.0;  // voxels
  double max_grid_cells = 80e6;  // cells of the dense verification grid (coarsened above)
  // Pinned-pose check on the accepted pose: eigenvalues of the translational block of the final
  // point-to-plane normal matrix (sum w n n^T); smallest / largest below this means the pose can
  // slide along the weakest direction (a single wall, a featureless corridor) and is rejected.
  double min_constraint_ratio = 0.03;  // unitless, in [0, 1]; 0 disables the check
  // Shifted re-verification: the accepted pose moved by +-shift_cells working cells along each
  // principal direction of that matrix must lose at least min_shift_drop of its occupancy score.
  double shift_cells = 2.0;     // working cells; 0 disables the check
  double min_shift_drop = 0.0;  // unitless share of the score; at 0 only a shifted pose that
                                // scores better than the accepted one (no optimum) rejects it
  // A pose below min_constraint_ratio is still accepted when each shifted pose loses at least
  // this share of the score: occupancy pins it where the matched surfaces' normals do not (an
  // overlap of gently sloping ground). Above 1 never (the ratio alone decides).
  double weak_constraint_shift_drop = 0.04;  // unitless share of the score
};

// The "verify.*" keys of `params` (without the pipeline prefix).
ParamTable VerifyParamTable(VerifyParams& params);

}  // namespace atlas::alignment
