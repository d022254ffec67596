#include "atlas/alignment/verify_params.h"

namespace atlas::alignment {

ParamTable VerifyParamTable(VerifyParams& v) {
  return {
      {"verify.max_points", &v.max_points, 100, 1e8},
      {"verify.max_conflict_ratio", &v.max_conflict_ratio, 0.0, 1.0},
      {"verify.max_accepted_conflict_ratio", &v.max_accepted_conflict_ratio, 0.0, 1.0},
      {"verify.min_overlap_fraction", &v.min_overlap_fraction, 0.0, 1.0},
      {"verify.min_agree_voxels", &v.min_agree_voxels, 0, 1e9},
      {"verify.conflict_weight", &v.conflict_weight, 0.0, 1e3},
      {"verify.margin", &v.margin, 0.0, 1.0},
      {"verify.distinct_translation", &v.distinct_translation, 0.0, 1e3},
      {"verify.distinct_rotation_deg", &v.distinct_rotation_deg, 0.0, 180.0},
      {"verify.distinct_translation_voxels", &v.distinct_translation_voxels, 0.0, 1e3},
      {"verify.max_grid_cells", &v.max_grid_cells, 1e3, 1e10},
      {"verify.min_constraint_ratio", &v.min_constraint_ratio, 0.0, 1.0},
      {"verify.shift_cells", &v.shift_cells, 0.0, 100.0},
      {"verify.min_shift_drop", &v.min_shift_drop, -1.0, 1.0},
      {"verify.weak_constraint_shift_drop", &v.weak_constraint_shift_drop, 0.0, 2.0},
  };
}

}  // namespace atlas::alignment
