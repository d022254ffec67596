#include "map_cloud.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "key_index.h"
#include "point_hash.h"

namespace atlas::alignment {
namespace {

int64_t CellOf(float v, double cell) { return static_cast<int64_t>(std::floor(v / cell)); }

uint64_t KeyOf(const Eigen::Vector3f& p, double cell) {
  return PackCell(CellOf(p.x(), cell), CellOf(p.y(), cell), CellOf(p.z(), cell));
}

// The low 21 bits of v spread to every third bit.
uint64_t SpreadBits(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<Eigen::Vector3f> OccupiedVoxelCentres(const octomap::OcTree& tree) {
  std::vector<Eigen::Vector3f> points;
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    if (size <= res * 1.5) {
      points.emplace_back(it.getX(), it.getY(), it.getZ());
      continue;
    }
    // A pruned occupied leaf: every voxel of its volume.
    const int n = static_cast<int>(std::lround(size / res));
    const Eigen::Vector3d corner(it.getX() - size / 2, it.getY() - size / 2, it.getZ() - size / 2);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          points.emplace_back(
              (corner + res * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5)).cast<float>());
        }
      }
    }
  }
  return points;
}

std::vector<Eigen::Vector3f> VoxelDownsample(const std::vector<Eigen::Vector3f>& points,
                                             double cell) {
  // Cells numbered in first-seen order keep the output deterministic.
  KeyIndex cells(points.size() / 4);
  std::vector<std::pair<Eigen::Vector3d, int>> sums;
  for (const auto& p : points) {
    bool inserted = false;
    const uint32_t c = cells.Insert(KeyOf(p, cell), &inserted);
    if (inserted) sums.emplace_back(Eigen::Vector3d::Zero(), 0);
    sums[c].first += p.cast<double>();
    ++sums[c].second;
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(sums.size());
  for (const auto& [sum, count] : sums) out.push_back((sum / count).cast<float>());
  return out;
}

void SortAlongMortonCurve(std::vector<Eigen::Vector3f>* points, double cell) {
  if (points->empty()) return;
  Eigen::Vector3f lo = points->front();
  for (const auto& p : *points) lo = lo.cwiseMin(p);
  const float inv_cell = static_cast<float>(1.0 / cell);
  std::vector<std::pair<uint64_t, uint32_t>> order(points->size());
  for (size_t i = 0; i < points->size(); ++i) {
    const Eigen::Vector3f c = ((*points)[i] - lo) * inv_cell;
    order[i] = {SpreadBits(static_cast<uint64_t>(c.x())) |
                    SpreadBits(static_cast<uint64_t>(c.y())) << 1 |
                    SpreadBits(static_cast<uint64_t>(c.z())) << 2,
                static_cast<uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  std::vector<Eigen::Vector3f> sorted;
  sorted.reserve(points->size());
  for (const auto& [code, i] : order) sorted.push_back((*points)[i]);
  *points = std::move(sorted);
}

std::vector<Eigen::Vector3f> EstimateNormals(const std::vector<Eigen::Vector3f>& points,
                                             double radius, int min_neighbours, int threads) {
  const PointHash hash(points, 2.0 * radius);
  const float radius2 = static_cast<float>(radius * radius);
  std::vector<Eigen::Vector3f> normals(points.size(), Eigen::Vector3f::Zero());
  const int64_t n = static_cast<int64_t>(points.size());
#pragma omp parallel for num_threads(std::max(1, threads)) schedule(dynamic, 256)
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = points[i];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    int count = 0;
    hash.ForEachCandidate(p, [&](uint32_t k) {
      const Eigen::Vector3f d = points[k] - p;
      if (d.squaredNorm() > radius2) return;
      const Eigen::Vector3d dd = d.cast<double>();
      sum += dd;
      sum_sq += dd * dd.transpose();
      ++count;
    });
    if (count < min_neighbours) continue;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d cov = sum_sq / count - mean * mean.transpose();
    // The closed form: several times cheaper than the iterative solver, and in double precision
    // accurate enough for the smallest eigenvector of a planar patch.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(cov);
    const Eigen::Vector3d ev = solver.eigenvalues();  // ascending
    // Planar: the smallest spread well below the middle one (not a blob), and the middle one
    // not negligible against the largest (not a line).
    if (ev(1) <= 0.0 || ev(0) > 0.3 * ev(1) || ev(1) < 0.05 * ev(2)) continue;
    normals[i] = solver.eigenvectors().col(0).cast<float>().normalized();
  }
  return normals;
}

void ForEachFreeRun(const octomap::OcTree& tree, double cell,
                    const std::function<void(const FreeRun&)>& visit) {
  // When the cell is the voxel times a power of two, a leaf larger than a cell is a union of
  // whole cells that no other leaf touches: its samples need no check for duplicates. That is
  // most samples of a large outdoor map.
  const double ratio = std::log2(cell / tree.getResolution());
  const bool nested = std::abs(ratio - std::round(ratio)) < 1e-6;
  KeyIndex seen;
  auto visit_once = [&](const Eigen::Vector3f& p) {
    bool inserted = false;
    seen.Insert(KeyOf(p, cell), &inserted);
    if (inserted) visit(FreeRun{p, 0.0f, 1});  // the first sample of a cell in leaf order
  };
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const Eigen::Vector3d centre(it.getX(), it.getY(), it.getZ());
    if (size <= cell) {
      // A leaf of exactly one cell is alone in it too (the voxel-sized leaves of a map sampled
      // at its resolution: most leaves, and the table would have to hold them all).
      if (nested && size > 0.5 * cell) {
        visit(FreeRun{centre.cast<float>(), 0.0f, 1});
      } else {
        visit_once(centre.cast<float>());
      }
      continue;
    }
    const int n = static_cast<int>(std::ceil(size / cell - 1e-6));
    const double step = size / n;
    const Eigen::Vector3d corner = centre - Eigen::Vector3d::Constant(size / 2);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3f bottom =
            (corner + step * Eigen::Vector3d(i + 0.5, j + 0.5, 0.5)).cast<float>();
        if (nested) {
          visit(FreeRun{bottom, static_cast<float>(step), n});
          continue;
        }
        for (int k = 0; k < n; ++k) {
          visit_once((corner + step * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5)).cast<float>());
        }
      }
    }
  }
}

std::vector<Eigen::Vector3f> FreeSamples(const octomap::OcTree& tree, double cell) {
  std::vector<Eigen::Vector3f> samples;
  ForEachFreeRun(tree, cell, [&](const FreeRun& run) {
    for (int k = 0; k < run.count; ++k) samples.push_back(run.Sample(k));
  });
  return samples;
}

}  // namespace atlas::alignment
