#include "map_signature.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace atlas::alignment {
namespace {

constexpr double kHeightBin = 0.10;  // metres
constexpr int kHeightBins = 40;      // 0-4 m, then one bin above
constexpr int kElevationBins = 10;

// Adds `values` (already bin indices) into hist[offset ...], normalised to `mass`.
void AddPart(const std::vector<int>& bins, int offset, float mass, std::vector<float>* hist) {
  if (bins.empty()) return;
  const float each = mass / static_cast<float>(bins.size());
  for (int b : bins) (*hist)[offset + b] += each;
}

// Extent along the principal horizontal axes (major, minor) and height: independent of yaw.
Eigen::Vector3d LeveledExtent(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p.head<2>().cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d d = p.head<2>().cast<double>() - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d major = eig.eigenvectors().col(1), minor = eig.eigenvectors().col(0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : points) {
    const Eigen::Vector2d d = p.head<2>().cast<double>() - mean;
    const Eigen::Vector3d q(d.dot(major), d.dot(minor), p.z());
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

}  // namespace

MapSignature ComputeSignature(const std::vector<Eigen::Vector3f>& points_level,
                              const std::vector<Eigen::Vector3f>& normals_level,
                              double resolution) {
  MapSignature signature;
  signature.resolution = resolution;
  signature.histogram.assign(kHeightBins + 1 + kElevationBins, 0.0f);
  if (points_level.empty()) return signature;
  std::vector<float> z(points_level.size());
  for (size_t i = 0; i < z.size(); ++i) z[i] = points_level[i].z();
  const size_t low_index = z.size() / 50;
  std::nth_element(z.begin(), z.begin() + low_index, z.end());
  const float base = z[low_index];
  std::vector<int> height_bins, elevation_bins;
  for (const auto& p : points_level) {
    const double h = std::max(0.0, static_cast<double>(p.z() - base));
    height_bins.push_back(std::min(kHeightBins, static_cast<int>(h / kHeightBin)));
  }
  for (const auto& n : normals_level) {
    if (n.squaredNorm() < 0.5f) continue;
    const double e = std::min(0.999, static_cast<double>(std::abs(n.z())));
    elevation_bins.push_back(static_cast<int>(e * kElevationBins));
  }
  AddPart(height_bins, 0, 0.5f, &signature.histogram);
  AddPart(elevation_bins, kHeightBins + 1, 0.5f, &signature.histogram);
  signature.extent = LeveledExtent(points_level);
  return signature;
}

double SignatureSimilarity(const MapSignature& a, const MapSignature& b) {
  if (a.histogram.size() != b.histogram.size() || a.histogram.empty()) return 0.0;
  double intersection = 0.0, mass_a = 0.0, mass_b = 0.0;
  for (size_t i = 0; i < a.histogram.size(); ++i) {
    intersection += std::min(a.histogram[i], b.histogram[i]);
    mass_a += a.histogram[i];
    mass_b += b.histogram[i];
  }
  const double mass = std::max(mass_a, mass_b);
  return mass > 0 ? std::clamp(intersection / mass, 0.0, 1.0) : 0.0;
}

}  // namespace atlas::alignment
