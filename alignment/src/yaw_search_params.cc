#include "atlas/alignment/yaw_search_params.h"

namespace atlas::alignment {

ParamTable YawSearchParamTable(YawSearchParams& p) {
  ParamTable table = {
      {"cloud.working_resolution", &p.cloud.working_resolution, 0.005, 2.0},
      {"cloud.normal_radius_cells", &p.cloud.normal_radius_cells, 1.0, 10.0},
      {"cloud.min_normal_neighbours", &p.cloud.min_normal_neighbours, 3, 1000},
      {"level.max_tilt_deg", &p.level.max_tilt_deg, 0.0, 45.0},
      {"level.band_deg", &p.level.band_deg, 1.0, 45.0},
      {"level.iterations", &p.level.iterations, 1, 20},
      {"level.min_points", &p.level.min_points, 1, 1e9},
      {"level.floor_weight", &p.level.floor_weight, 0.0, 100.0},
      {"search.cell", &p.search.cell, 0.02, 5.0},
      {"search.yaw_step_deg", &p.search.yaw_step_deg, 0.1, 30.0},
      {"search.wall_normal_max_z", &p.search.wall_normal_max_z, 0.0, 1.0},
      {"search.wall_height_cap", &p.search.wall_height_cap, 0.01, 100.0},
      {"search.free_height_cap", &p.search.free_height_cap, 0.01, 100.0},
      {"search.free_penalty", &p.search.free_penalty, 0.0, 100.0},
      {"search.reverse_free_penalty", &p.search.reverse_free_penalty, 0.0, 100.0},
      {"search.peaks_per_yaw", &p.search.peaks_per_yaw, 1, 100},
      {"search.top_k", &p.search.top_k, 1, 1000},
      {"search.nms_radius", &p.search.nms_radius, 0.0, 100.0},
      {"search.nms_yaw_deg", &p.search.nms_yaw_deg, 0.0, 180.0},
      {"search.max_grid_side", &p.search.max_grid_side, 64, 8192},
      {"search.coarse_factor", &p.search.coarse_factor, 1, 8},
      {"search.coarse_yaw_step_deg", &p.search.coarse_yaw_step_deg, 0.1, 30.0},
      {"search.refine_yaws", &p.search.refine_yaws, 1, 1000},
      {"search.coarse_min_cells", &p.search.coarse_min_cells, 0, 1 << 26},
      {"height.horizontal_normal_min_z", &p.height.horizontal_normal_min_z, 0.0, 1.0},
      {"height.other_weight", &p.height.other_weight, 0.0, 1.0},
      {"height.peaks", &p.height.peaks, 1, 10},
      {"height.min_separation", &p.height.min_separation, 0.0, 100.0},
      {"height.min_peak_ratio", &p.height.min_peak_ratio, 0.0, 1.0},
      {"height.max_model_points", &p.height.max_model_points, 100, 1e8},
      {"icp.coarse_distance", &p.icp.coarse_distance, 0.01, 10.0},
      {"icp.fine_distance", &p.icp.fine_distance, 0.0, 10.0},
      {"icp.levels", &p.icp.levels, 1, 10},
      {"icp.max_iterations", &p.icp.max_iterations, 1, 1000},
      {"icp.max_points", &p.icp.max_points, 10, 1e7},
      {"icp.convergence_translation", &p.icp.convergence_translation, 0.0, 1.0},
      {"icp.convergence_rotation_deg", &p.icp.convergence_rotation_deg, 0.0, 10.0},
      {"icp.damping", &p.icp.damping, 0.0, 1e3},
      {"icp.min_correspondences", &p.icp.min_correspondences, 3, 1e9},
      {"icp.final_full_resolution", &p.icp.final_full_resolution},
      {"icp.skip_finest", &p.icp.skip_finest},
      {"icp.skip_finest_max_score", &p.icp.skip_finest_max_score, -100.0, 100.0},
      {"refine.max_translation", &p.refine.max_translation, 0.0, 1e3},
      {"refine.max_rotation_deg", &p.refine.max_rotation_deg, 0.0, 180.0},
  };
  for (ParamRef& ref : VerifyParamTable(p.verify)) table.push_back(std::move(ref));
  return table;
}

}  // namespace atlas::alignment
