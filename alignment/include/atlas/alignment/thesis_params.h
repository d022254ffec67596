// Parameters of the thesis pipelines (2021 thesis on merging octomaps with unknown initial poses,
// chapter 8): preprocessing, keypoints, descriptors, SAC-IA / GCC, ICP / OICP / NDT, model
// extraction, validation. Every field has an in-class default and a unit.
//
// Radii given as 0 are derived from the map resolution (the research code's radii suit 2 cm
// maps; ours are 2-20 cm): the factor next to the radius says how many voxel edges it spans.
// Value types, thread-compatible.
#pragma once

#include "atlas/alignment/param_table.h"
#include "atlas/alignment/verify_params.h"

namespace atlas::alignment {

// Section 8.5.1: preparing an occupied-voxel cloud for features.
struct ThesisPreprocessParams {
  bool crop_z = false;               // keep only points with z_min <= z <= z_max
  double z_min = -1e9;               // metres, tree frame
  double z_max = 1e9;                // metres, tree frame
  bool remove_floor = true;          // fit a floor plane with RANSAC and drop its inliers
  double floor_distance = 0.0;       // RANSAC inlier distance, metres; 0 = 1.5 x resolution
  int floor_max_iterations = 500;    // RANSAC iterations, count
  double floor_max_tilt_deg = 10.0;  // plane normal must be within this of +z, degrees
  double floor_min_fraction = 0.05;  // plane must hold this fraction of the points, ratio
  double floor_max_below = 0.05;     // a floor has at most this fraction of points below it, ratio
  int floor_attempts = 3;           // horizontal planes tried (ceilings, tables are skipped), count
  double floor_min_interior = 0.2;  // share of the plane's cells whose 4 neighbours are on it
                                    // too: a floor is a surface, a crop's cut through walls is
                                    // lines (the thesis's crops start at z = 0), ratio
  double voxel_size = 0.0;          // voxel-grid leaf, metres; 0 = no downsampling (already voxels)
  bool remove_outliers = true;      // statistical outlier removal
  int sor_mean_k = 20;              // neighbours for the mean distance, count
  double sor_stddev_mul = 2.0;      // keep points within mean + mul x stddev, ratio
  int normal_k = 20;                // neighbours for normal estimation, count
};

// Section 8.5.3: keypoints (ISS, or uniform sampling in "thesis-uniform-*" methods).
struct ThesisKeypointParams {
  double salient_radius = 0.0;         // ISS salient radius, metres; 0 = factor x resolution
  double salient_radius_factor = 6.0;  // voxel edges (0.12 m at 2 cm in the research code)
  double non_max_radius = 0.0;         // ISS non-maximum suppression radius, metres; 0 = factor
  double non_max_radius_factor = 4.0;  // voxel edges (0.08 m at 2 cm)
  double gamma21 = 0.975;              // ISS eigenvalue ratio bound lambda2/lambda1, ratio
  double gamma32 = 0.975;              // ISS eigenvalue ratio bound lambda3/lambda2, ratio
  int min_neighbors = 6;               // ISS minimum neighbours in the salient radius, count
  double uniform_radius = 0.0;         // uniform sampling leaf, metres; 0 = factor x resolution
  double uniform_radius_factor = 5.0;  // voxel edges
};

// Section 8.5.4: local descriptors (SHOT, or FPFH in "thesis-fpfh-*" methods).
struct ThesisDescriptorParams {
  double shot_radius = 1.0;          // SHOT support radius, metres
  double fpfh_radius = 0.0;          // FPFH support radius, metres; 0 = factor x resolution
  double fpfh_radius_factor = 10.0;  // voxel edges
};

// Section 8.5.5: SAC-IA global registration.
struct ThesisSacIaParams {
  int max_iterations = 1000;         // RANSAC iterations, count
  double min_sample_distance = 0.2;  // between sampled keypoints, metres
  // The research code drew 5 samples, each from its 10 nearest descriptors. With keypoints as
  // sparse as our 5-10 cm maps give (a few dozen per block), a sample of 5 is then almost
  // never all correct: on a geb079 block (8 cm) 10/5 ended 79 deg off, while 3/3 (and 5/3)
  // found the pose exactly. Set 10 and 5 to run the research configuration.
  int num_samples = 3;                       // correspondences per hypothesis, count (>= 3)
  int correspondence_randomness = 3;         // nearest descriptors to draw from, count
  double max_correspondence_distance = 0.0;  // inlier distance of its error metric, metres;
                                             // 0 = 3 x resolution
};

// Section 8.5.6: geometric consistency grouping.
struct ThesisGccParams {
  double gc_size = 0.01;        // consensus set resolution, metres (research code default)
  int gc_threshold = 5;         // minimum cluster size, correspondences
  double gc_size_factor = 1.0;  // gc_size is raised to at least factor x resolution, voxels
  double max_descriptor_distance = 0.25;  // squared descriptor distance to accept a match
};

// Section 8.5.7: ICP refinement on the scene cropped to the model's box plus a margin.
struct ThesisIcpParams {
  int max_iterations = 500;                  // count
  double max_correspondence_distance = 0.5;  // metres
  double scene_margin = 2.5;                 // scene crop grows the model box by this, metres
  double transformation_epsilon = 1e-8;      // convergence on transform change, squared units
  double euclidean_fitness_epsilon = 1e-6;   // convergence on mean squared error change, m^2
};

// Section 8.5.8: occupancy ICP (eq. 8.15-8.18): correspondences weighted by occupancy.
struct ThesisOicpParams {
  int max_iterations = 100;                  // count
  double max_correspondence_distance = 0.5;  // metres
  double scene_margin = 2.5;                 // metres
  double convergence_translation = 1e-4;     // stop when the update moves less, metres
  double convergence_rotation_deg = 1e-3;    // and rotates less, degrees
};

// Section 8.5.9: NDT refinement.
struct ThesisNdtParams {
  double resolution = 0.5;                // NDT cell edge, metres
  double step_size = 0.05;                // More-Thuente maximum step, metres
  int max_iterations = 300;               // count
  double transformation_epsilon = 0.001;  // convergence, metres
  double scene_margin = 2.5;              // metres
};

// Section 8.5.2: cutting the model into blocks.
struct ThesisBlockParams {
  double block_size = 3.0;  // block edge in x-y (and z for 3D grids), metres
  double overlap = 0.0;     // blocks grow by this on each side, metres; 0 = the
                            // descriptor radius, so descriptors at edges are not cut
  double tall_ratio = 1.5;  // 3D grid when the model height exceeds ratio x block_size
  int min_points = 400;     // a block needs this many points, count
  int min_keypoints = 40;   // and this many keypoints, count
  int threads = 0;          // blocks run in parallel; 0 = the pipeline's thread count
  bool early_stop = true;   // stop once a block passes validation
  int max_blocks = 0;       // visit at most this many blocks; 0 = all
};

// Section 8.5.10: validation (eq. 8.28-8.35).
struct ThesisScoreParams {
  double max_range = 0.0;            // correspondences farther than this are not counted, metres;
                                     // 0 = ICP max correspondence distance
  double fs_max = 0.05;              // accept when f_s below, m^2
  double fs1_max = 0.05;             // accept when f_s1 below (also the early-stop bound), m^2
  double fs2_max = 0.05;             // accept when f_s2 below, m^2
  double min_inlier_fraction = 0.1;  // model points with a correspondence, ratio
  // Not in the thesis: the selected hypothesis must also pass the default pipeline's occupancy
  // verification (ThesisParams::verify), because f_s, f_s1 and f_s2 accept 180 deg flips and
  // corridor repeats whose points lie close to scene points. false = the thesis as published.
  bool occupancy_check = true;
};

struct ThesisParams {
  ThesisPreprocessParams preprocess;   // keys "preprocess.*"
  ThesisKeypointParams keypoints;      // keys "iss.*", "uniform.*"
  ThesisDescriptorParams descriptors;  // keys "shot.*", "fpfh.*"
  ThesisSacIaParams sac_ia;            // keys "sac_ia.*"
  ThesisGccParams gcc;                 // keys "gcc.*"
  ThesisIcpParams icp;                 // keys "icp.*"
  ThesisOicpParams oicp;               // keys "oicp.*"
  ThesisNdtParams ndt;                 // keys "ndt.*"
  ThesisBlockParams blocks;            // keys "blocks.*"
  ThesisScoreParams scores;            // keys "scores.*"
  VerifyParams verify;                 // keys "verify.*" (used when scores.occupancy_check)
};

// Named references into `params` for SetAlignerParam (keys without the "thesis." prefix), e.g.
// "iss.salient_radius", "icp.max_iterations", "blocks.threads".
ParamTable ThesisParamTable(ThesisParams& params);

}  // namespace atlas::alignment
