#include "atlas/alignment/thesis_params.h"

namespace atlas::alignment {

ParamTable ThesisParamTable(ThesisParams& p) {
  constexpr double kBig = 1e9;
  ThesisPreprocessParams& pre = p.preprocess;
  ThesisKeypointParams& kp = p.keypoints;
  ThesisDescriptorParams& de = p.descriptors;
  ThesisSacIaParams& sac = p.sac_ia;
  ThesisGccParams& gcc = p.gcc;
  ThesisIcpParams& icp = p.icp;
  ThesisOicpParams& oicp = p.oicp;
  ThesisNdtParams& ndt = p.ndt;
  ThesisBlockParams& bl = p.blocks;
  ThesisScoreParams& sc = p.scores;
  ParamTable table = {
      {"preprocess.crop_z", &pre.crop_z},
      {"preprocess.z_min", &pre.z_min, -kBig, kBig},
      {"preprocess.z_max", &pre.z_max, -kBig, kBig},
      {"preprocess.remove_floor", &pre.remove_floor},
      {"preprocess.floor_distance", &pre.floor_distance, 0.0, 10.0},
      {"preprocess.floor_max_iterations", &pre.floor_max_iterations, 1, 1e6},
      {"preprocess.floor_max_tilt_deg", &pre.floor_max_tilt_deg, 0.0, 90.0},
      {"preprocess.floor_min_fraction", &pre.floor_min_fraction, 0.0, 1.0},
      {"preprocess.floor_max_below", &pre.floor_max_below, 0.0, 1.0},
      {"preprocess.floor_attempts", &pre.floor_attempts, 1, 20},
      {"preprocess.floor_min_interior", &pre.floor_min_interior, 0.0, 1.0},
      {"preprocess.voxel_size", &pre.voxel_size, 0.0, 100.0},
      {"preprocess.remove_outliers", &pre.remove_outliers},
      {"preprocess.sor_mean_k", &pre.sor_mean_k, 1, 1000},
      {"preprocess.sor_stddev_mul", &pre.sor_stddev_mul, 0.0, 100.0},
      {"preprocess.normal_k", &pre.normal_k, 3, 1000},
      {"iss.salient_radius", &kp.salient_radius, 0.0, 100.0},
      {"iss.salient_radius_factor", &kp.salient_radius_factor, 0.1, 1000.0},
      {"iss.non_max_radius", &kp.non_max_radius, 0.0, 100.0},
      {"iss.non_max_radius_factor", &kp.non_max_radius_factor, 0.1, 1000.0},
      {"iss.gamma21", &kp.gamma21, 0.0, 1.0},
      {"iss.gamma32", &kp.gamma32, 0.0, 1.0},
      {"iss.min_neighbors", &kp.min_neighbors, 1, 10000},
      {"uniform.radius", &kp.uniform_radius, 0.0, 100.0},
      {"uniform.radius_factor", &kp.uniform_radius_factor, 0.1, 1000.0},
      {"shot.radius", &de.shot_radius, 1e-3, 100.0},
      {"fpfh.radius", &de.fpfh_radius, 0.0, 100.0},
      {"fpfh.radius_factor", &de.fpfh_radius_factor, 0.1, 1000.0},
      {"sac_ia.max_iterations", &sac.max_iterations, 1, 1e7},
      {"sac_ia.min_sample_distance", &sac.min_sample_distance, 0.0, 100.0},
      {"sac_ia.num_samples", &sac.num_samples, 3, 100},
      {"sac_ia.correspondence_randomness", &sac.correspondence_randomness, 1, 1000},
      {"sac_ia.max_correspondence_distance", &sac.max_correspondence_distance, 0.0, 100.0},
      {"gcc.size", &gcc.gc_size, 1e-4, 100.0},
      {"gcc.threshold", &gcc.gc_threshold, 3, 100000},
      {"gcc.size_factor", &gcc.gc_size_factor, 0.0, 1000.0},
      {"gcc.max_descriptor_distance", &gcc.max_descriptor_distance, 0.0, 1e9},
      {"icp.max_iterations", &icp.max_iterations, 1, 1e6},
      {"icp.max_correspondence_distance", &icp.max_correspondence_distance, 1e-4, 100.0},
      {"icp.scene_margin", &icp.scene_margin, 0.0, 1000.0},
      {"icp.transformation_epsilon", &icp.transformation_epsilon, 0.0, 1.0},
      {"icp.euclidean_fitness_epsilon", &icp.euclidean_fitness_epsilon, 0.0, 1.0},
      {"oicp.max_iterations", &oicp.max_iterations, 1, 1e6},
      {"oicp.max_correspondence_distance", &oicp.max_correspondence_distance, 1e-4, 100.0},
      {"oicp.scene_margin", &oicp.scene_margin, 0.0, 1000.0},
      {"oicp.convergence_translation", &oicp.convergence_translation, 0.0, 1.0},
      {"oicp.convergence_rotation_deg", &oicp.convergence_rotation_deg, 0.0, 10.0},
      {"ndt.resolution", &ndt.resolution, 0.01, 100.0},
      {"ndt.step_size", &ndt.step_size, 1e-4, 10.0},
      {"ndt.max_iterations", &ndt.max_iterations, 1, 1e6},
      {"ndt.transformation_epsilon", &ndt.transformation_epsilon, 0.0, 1.0},
      {"ndt.scene_margin", &ndt.scene_margin, 0.0, 1000.0},
      {"blocks.block_size", &bl.block_size, 0.1, 1000.0},
      {"blocks.overlap", &bl.overlap, 0.0, 100.0},
      {"blocks.tall_ratio", &bl.tall_ratio, 0.1, 1000.0},
      {"blocks.min_points", &bl.min_points, 1, 1e9},
      {"blocks.min_keypoints", &bl.min_keypoints, 3, 1e9},
      {"blocks.threads", &bl.threads, 0, 256},
      {"blocks.early_stop", &bl.early_stop},
      {"blocks.max_blocks", &bl.max_blocks, 0, 1e9},
      {"scores.max_range", &sc.max_range, 0.0, 100.0},
      {"scores.fs_max", &sc.fs_max, 0.0, 1e6},
      {"scores.fs1_max", &sc.fs1_max, 0.0, 1e6},
      {"scores.fs2_max", &sc.fs2_max, 0.0, 1e6},
      {"scores.min_inlier_fraction", &sc.min_inlier_fraction, 0.0, 1.0},
      {"scores.occupancy_check", &sc.occupancy_check},
  };
  for (ParamRef& ref : VerifyParamTable(p.verify)) table.push_back(std::move(ref));
  return table;
}

}  // namespace atlas::alignment
