#include "preprocess.h"

#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "pcl_bridge.h"

namespace atlas::alignment {
namespace {

// Share of the plane's occupied x-y cells (one voxel edge) whose four neighbours are occupied
// too. A floor is a filled surface (high); the bottom layer of a crop that cut the walls is a
// set of lines (near zero), though it is just as flat and has nothing below it.
double InteriorFraction(const StageCloud& cloud, const pcl::Indices& inliers) {
  const double cell = EffectiveResolution(cloud);
  std::unordered_set<int64_t> cells;
  // Shifted as unsigned: a left shift of a negative cell index is undefined behaviour.
  auto key = [](int64_t x, int64_t y) {
    return static_cast<int64_t>((static_cast<uint64_t>(x) << 32) ^
                                (static_cast<uint64_t>(y) & 0xFFFFFFFFu));
  };
  for (const auto i : inliers) {
    cells.insert(key(static_cast<int64_t>(std::floor(cloud.points[i].x() / cell)),
                     static_cast<int64_t>(std::floor(cloud.points[i].y() / cell))));
  }
  if (cells.empty()) return 0.0;
  size_t interior = 0;
  std::unordered_set<int64_t> counted;
  for (const auto i : inliers) {
    const int64_t x = static_cast<int64_t>(std::floor(cloud.points[i].x() / cell));
    const int64_t y = static_cast<int64_t>(std::floor(cloud.points[i].y() / cell));
    if (!counted.insert(key(x, y)).second) continue;
    if (cells.count(key(x + 1, y)) && cells.count(key(x - 1, y)) && cells.count(key(x, y + 1)) &&
        cells.count(key(x, y - 1))) {
      ++interior;
    }
  }
  return static_cast<double>(interior) / cells.size();
}

}  // namespace

StageCloud CropZBand(const StageCloud& cloud, double z_min, double z_max) {
  std::vector<int> keep;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double z = cloud.points[i].z();
    if (z >= z_min && z <= z_max) keep.push_back(static_cast<int>(i));
  }
  return SubsetCloud(cloud, keep);
}

FloorPlane FitFloorPlane(const StageCloud& cloud, const ThesisPreprocessParams& params) {
  FloorPlane result;
  if (cloud.size() < 3) return result;
  const double distance =
      params.floor_distance > 0.0 ? params.floor_distance : 1.5 * EffectiveResolution(cloud);
  pcl::PointCloud<pcl::PointXYZ>::Ptr all = ToPclXyz(cloud);
  pcl::IndicesPtr remaining(new pcl::Indices(cloud.size()));
  for (size_t i = 0; i < cloud.size(); ++i) (*remaining)[i] = static_cast<int>(i);
  const size_t min_inliers =
      static_cast<size_t>(std::max(3.0, params.floor_min_fraction * cloud.size()));

  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  // A plane constrained to be perpendicular to z within the tilt bound: the floor of a map that
  // is roughly gravity-aligned, at whatever height it lies.
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(params.floor_max_tilt_deg * M_PI / 180.0);
  seg.setDistanceThreshold(distance);
  seg.setMaxIterations(params.floor_max_iterations);
  seg.setInputCloud(all);

  for (int attempt = 0; attempt < params.floor_attempts; ++attempt) {
    if (remaining->size() < min_inliers) break;
    seg.setIndices(remaining);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    seg.segment(inliers, coefficients);
    if (inliers.indices.size() < min_inliers || coefficients.values.size() != 4) break;
    Eigen::Vector4f c(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                      coefficients.values[3]);
    const float norm = c.head<3>().norm();
    if (norm <= 0.0f) break;
    c /= norm;
    if (c.z() < 0.0f) c = -c;
    // A floor has (almost) nothing below it; a ceiling or table top has the room below.
    size_t below = 0;
    for (const Eigen::Vector3f& p : cloud.points) {
      if (c.head<3>().dot(p) + c.w() < -2.0 * distance) ++below;
    }
    if (below <= params.floor_max_below * cloud.size() &&
        InteriorFraction(cloud, inliers.indices) >= params.floor_min_interior) {
      result.found = true;
      result.coefficients = c;
      result.inliers = static_cast<int>(inliers.indices.size());
      result.tilt_deg = std::acos(std::min(1.0f, c.z())) * 180.0 / M_PI;
      return result;
    }
    // Not a floor: drop its inliers and look for the next horizontal plane.
    std::vector<char> is_inlier(cloud.size(), 0);
    for (const auto i : inliers.indices) is_inlier[i] = 1;
    pcl::IndicesPtr next(new pcl::Indices);
    for (const auto i : *remaining) {
      if (!is_inlier[i]) next->push_back(i);
    }
    remaining = next;
  }
  return result;
}

StageCloud RemovePlane(const StageCloud& cloud, const FloorPlane& plane, double distance) {
  if (!plane.found) return cloud;
  std::vector<int> keep;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const double signed_distance =
        plane.coefficients.head<3>().dot(cloud.points[i]) + plane.coefficients.w();
    if (signed_distance > distance) keep.push_back(static_cast<int>(i));
  }
  return SubsetCloud(cloud, keep);
}

StageCloud VoxelGridFilter(const StageCloud& cloud, double leaf) {
  if (leaf <= 0.0 || cloud.empty()) return cloud;
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double probability = 0.0;
    int count = 0;
  };
  auto key_of = [leaf](const Eigen::Vector3f& p) {
    const int64_t x = static_cast<int64_t>(std::floor(p.x() / leaf)) & 0x1FFFFF;
    const int64_t y = static_cast<int64_t>(std::floor(p.y() / leaf)) & 0x1FFFFF;
    const int64_t z = static_cast<int64_t>(std::floor(p.z() / leaf)) & 0x1FFFFF;
    return (x << 42) | (y << 21) | z;
  };
  std::unordered_map<int64_t, int> cell_of_key;
  std::vector<Cell> cells;
  const bool normals = cloud.has_normals();
  const bool probabilities = cloud.has_probabilities();
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto [it, inserted] = cell_of_key.emplace(key_of(cloud.points[i]), cells.size());
    if (inserted) cells.emplace_back();
    Cell& cell = cells[it->second];
    cell.sum += cloud.points[i].cast<double>();
    if (normals) cell.normal += cloud.normals[i].cast<double>();
    if (probabilities) cell.probability += cloud.probabilities[i];
    ++cell.count;
  }
  StageCloud out;
  out.resolution = std::max(cloud.resolution, leaf);
  for (const Cell& cell : cells) {
    out.points.push_back((cell.sum / cell.count).cast<float>());
    if (normals) {
      const double norm = cell.normal.norm();
      out.normals.push_back(norm > 0 ? Eigen::Vector3f((cell.normal / norm).cast<float>())
                                     : Eigen::Vector3f::UnitZ());
    }
    if (probabilities)
      out.probabilities.push_back(static_cast<float>(cell.probability / cell.count));
  }
  return out;
}

StageCloud RemoveStatisticalOutliers(const StageCloud& cloud, int mean_k, double stddev_mul) {
  if (cloud.size() <= static_cast<size_t>(mean_k)) return cloud;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(ToPclXyz(cloud));
  sor.setMeanK(mean_k);
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices kept;
  sor.filter(kept);
  return SubsetCloud(cloud, std::vector<int>(kept.begin(), kept.end()));
}

StageCloud EstimateNormals(const StageCloud& cloud, int k, int threads) {
  if (cloud.size() < 3) return StageCloud{{}, {}, {}, cloud.resolution};
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(std::max(1, threads));
  estimation.setInputCloud(ToPclXyz(cloud));
  estimation.setKSearch(std::min<int>(k, static_cast<int>(cloud.size()) - 1));
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  std::vector<int> keep;
  std::vector<Eigen::Vector3f> kept_normals;
  for (size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) continue;
    keep.push_back(static_cast<int>(i));
    kept_normals.push_back(n);
  }
  StageCloud out = SubsetCloud(cloud, keep);
  out.normals = std::move(kept_normals);
  return out;
}

PreprocessResult Preprocess(const StageCloud& input, const ThesisPreprocessParams& params,
                            int threads) {
  PreprocessResult result;
  result.input_points = input.size();
  StageCloud cloud = params.crop_z ? CropZBand(input, params.z_min, params.z_max) : input;
  cloud.normals.clear();
  if (params.remove_floor) {
    result.floor = FitFloorPlane(cloud, params);
    if (result.floor.found) {
      const double distance =
          params.floor_distance > 0.0 ? params.floor_distance : 1.5 * EffectiveResolution(cloud);
      const size_t before = cloud.size();
      cloud = RemovePlane(cloud, result.floor, distance);
      result.floor_removed = before - cloud.size();
    }
  }
  cloud = VoxelGridFilter(cloud, params.voxel_size);
  if (params.remove_outliers) {
    const size_t before = cloud.size();
    cloud = RemoveStatisticalOutliers(cloud, params.sor_mean_k, params.sor_stddev_mul);
    result.outliers_removed = before - cloud.size();
  }
  result.cloud = EstimateNormals(cloud, params.normal_k, threads);
  return result;
}

}  // namespace atlas::alignment
