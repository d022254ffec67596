// Parameters of the default pipeline ("default" / "yaw-search"): gravity leveling from normals,
// exhaustive yaw + x-y search by 2D correlation of wall and free-space images, a 1D height
// search, point-to-plane ICP, and occupancy verification on the octrees. Every field has an
// in-class default and a unit. Value types, thread-compatible.
#pragma once

#include "atlas/alignment/param_table.h"
#include "atlas/alignment/verify_params.h"

namespace atlas::alignment {

// Working clouds: occupied voxels downsampled to one centroid per cell, with PCA normals.
struct YawCloudParams {
  double working_resolution = 0.10;  // metres; cell of the search / ICP clouds, rounded to a
                                     // whole multiple (>= 1) of the map resolution
  double normal_radius_cells = 2.5;  // neighbour radius for normals, in working cells
  int min_normal_neighbours = 5;     // fewer neighbours: the point gets no normal
};

// Gravity leveling (no floor needed): wall normals are horizontal, floor/ceiling normals vertical.
struct LevelingParams {
  double max_tilt_deg = 10.0;  // degrees; a larger estimated tilt is not trusted (no leveling)
  double band_deg = 25.0;      // degrees; a normal within this of horizontal (vertical) is a
                               // wall (floor) normal
  int iterations = 3;          // re-classify normals around the new up vector this many times
  int min_points = 100;        // fewer classified normals: the map is left as it is
  double floor_weight = 1.0;   // weight of floor/ceiling normals relative to wall normals
};

// 2D correlation over yaw and x-y (FFT over all shifts for every yaw step).
struct CorrelationParams {
  double cell = 0.20;                 // metres; 2D cell edge of the wall / free images
  double yaw_step_deg = 2.0;          // degrees; yaw sampling over the full circle
  double wall_normal_max_z = 0.5;     // |n_z| below this marks a wall point (unitless)
  double wall_height_cap = 1.0;       // metres; column wall height counted at most this much
  double free_height_cap = 1.0;       // metres; free column height that counts as fully free
  double free_penalty = 1.0;          // weight of model walls on scene free space (unitless)
  double reverse_free_penalty = 1.0;  // weight of scene walls on model free space (unitless)
  int peaks_per_yaw = 3;              // local maxima kept per yaw step
  int top_k = 20;                     // hypotheses passed on to height search / ICP / verification
  double nms_radius = 1.0;            // metres; peaks closer than this (and nms_yaw) are one
  double nms_yaw_deg = 5.0;           // degrees
  int max_grid_side = 512;            // cells; larger maps use a coarser cell automatically
  // Coarse to fine: all yaws first on images this many times coarser (1: no coarse pass), then
  // only the fine yaws around the best refine_yaws coarse yaws at the full resolution.
  int coarse_factor = 2;             // unitless
  double coarse_yaw_step_deg = 4.0;  // degrees; yaw sampling of the coarse pass
  int refine_yaws = 16;              // coarse yaws refined (each covers a coarse step of yaw)
  int coarse_min_cells = 16384;      // cells of the full-resolution FFT grid (128 x 128) below
                                     // which the coarse pass is skipped
};

// The terrain search: a second source of yaw + x-y hypotheses from the ground's slopes, for maps
// whose overlap holds little wall (outdoors). Its hypotheses join the wall search's.
struct TerrainParams {
  bool enabled = true;
  double column_cell = 0.3;              // metres; ground columns kept per map
  double horizontal_normal_min_z = 0.8;  // |n_z| at least: a ground point (unitless)
  double layer = 0.3;                    // metres above a column's lowest ground point kept
  double cell = 0.6;                     // metres; image cell (coarser for large maps)
  int max_grid_side = 512;               // cells
  double max_slope = 0.3;                // slopes capped at this (rise over run, unitless)
  double yaw_step_deg = 3.0;             // degrees
  double min_signal = 4.0;               // m^2 of slope energy either ground must carry
  int peaks_per_yaw = 2;                 // local maxima kept per yaw step
  int top_k = 8;                         // hypotheses added to the wall search's
  double nms_radius = 2.0;               // metres; peaks closer than this (and nms_yaw) are one
  double nms_yaw_deg = 5.0;              // degrees
};

// Height offset per yaw + x-y hypothesis: a vote histogram over z_scene - z_model in shared
// columns, where horizontal surfaces count fully and everything else by other_weight.
struct HeightParams {
  double horizontal_normal_min_z = 0.8;  // |n_z| at least: a horizontal surface (unitless)
  double other_weight = 0.1;             // vote weight of a wall / tree / unknown-normal point
  int peaks = 1;                         // height hypotheses kept per yaw hypothesis (more
                                         // let a flipped pose pass on repeated structure)
  double min_separation = 0.5;           // metres between two kept peaks
  double min_peak_ratio = 0.3;           // a further peak needs this share of the best's votes
  int max_model_points = 20000;          // model points that vote (fixed stride)
};

// Point-to-plane ICP in the leveled frames, coarse to fine (thesis 8.5.4 uses point-to-point).
struct IcpParams {
  double coarse_distance = 0.6;           // metres; correspondence radius of the first level
  double fine_distance = 0.12;            // metres; of the last level (0: 1.5 x working resolution)
  int levels = 3;                         // radius halves per level down to fine_distance
  int max_iterations = 30;                // per level
  int max_points = 6000;                  // model points per level (subsampled)
  double convergence_translation = 5e-4;  // metres; stop a level below this update
  double convergence_rotation_deg = 0.01;  // degrees
  double damping = 1e-3;                   // Levenberg damping on the normal equations (unitless)
  int min_correspondences = 50;            // fewer: the hypothesis is dropped
  bool final_full_resolution = true;       // a last level with full-resolution model points
  // A hypothesis that fails occupancy verification after the coarse levels with a score at most
  // skip_finest_max_score is judged there, without the finest level (the costliest, and it
  // moves a pose by centimetres only).
  bool skip_finest = true;
  double skip_finest_max_score = 0.0;  // unitless occupancy score (agree - weight x conflict)
};

// Aligner::Refine(): local refinement from a given guess. A refined pose farther than this from
// the guess is refused (the guess was wrong, or the ICP slid into another optimum), measured at
// the model's centroid like the distinctness of two poses.
struct RefineParams {
  double max_translation = 1.0;    // metres
  double max_rotation_deg = 10.0;  // degrees
};

struct YawSearchParams {
  YawCloudParams cloud;      // keys "cloud.*"
  LevelingParams level;      // keys "level.*"
  CorrelationParams search;  // keys "search.*"
  TerrainParams terrain;     // keys "terrain.*"
  HeightParams height;       // keys "height.*"
  IcpParams icp;             // keys "icp.*"
  VerifyParams verify;       // keys "verify.*"
  RefineParams refine;       // keys "refine.*"
};

// Named references into `params` for SetAlignerParam (keys without the "yaw." prefix).
ParamTable YawSearchParamTable(YawSearchParams& params);

}  // namespace atlas::alignment
