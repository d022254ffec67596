#include "icp_local.h"

#include <pcl/registration/icp.h>

#include "pcl_bridge.h"

namespace atlas::alignment {
namespace {

// PCL keeps the number of iterations it ran in a protected member only.
class CountingIcp : public pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> {
 public:
  int iterations() const { return nr_iterations_; }
};

}  // namespace

RegistrationResult RefineIcp(const StageCloud& model, const StageCloud& scene,
                             const Eigen::Matrix4f& T_scene_model_initial,
                             const ThesisIcpParams& params) {
  RegistrationResult result;
  result.T_target_source = T_scene_model_initial;
  const StageCloud target =
      CropSceneAroundModel(scene, model, T_scene_model_initial, params.scene_margin);
  if (model.size() < 3 || target.size() < 3) {
    result.reason = "too few points for ICP";
    return result;
  }
  CountingIcp icp;
  icp.setInputSource(ToPclXyz(model));
  icp.setInputTarget(ToPclXyz(target));
  icp.setMaximumIterations(params.max_iterations);
  icp.setMaxCorrespondenceDistance(params.max_correspondence_distance);
  icp.setTransformationEpsilon(params.transformation_epsilon);
  icp.setEuclideanFitnessEpsilon(params.euclidean_fitness_epsilon);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned, T_scene_model_initial);
  result.converged = icp.hasConverged();
  result.T_target_source = icp.getFinalTransformation();
  result.fitness = icp.getFitnessScore(params.max_correspondence_distance);
  result.iterations = icp.iterations();
  if (!result.converged) result.reason = "ICP did not converge";
  if (!result.T_target_source.allFinite()) {
    result.converged = false;
    result.T_target_source = T_scene_model_initial;
    result.reason = "ICP gave a non-finite transform";
  }
  return result;
}

}  // namespace atlas::alignment
