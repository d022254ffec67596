#include "map_cloud.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

uint64_t CellKey(const Eigen::Vector3f& p, double cell) {
  return PackCell(static_cast<int64_t>(std::floor(p.x() / cell)),
                  static_cast<int64_t>(std::floor(p.y() / cell)),
                  static_cast<int64_t>(std::floor(p.z() / cell)));
}

// Every cell any free leaf reaches, found the slow way: each leaf's own samples, all of them.
std::set<uint64_t> FreeCellsByEnumeration(const octomap::OcTree& tree, double cell) {
  std::set<uint64_t> cells;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::ceil(size / cell - 1e-6)));
    const Eigen::Vector3d corner =
        Eigen::Vector3d(it.getX(), it.getY(), it.getZ()) - Eigen::Vector3d::Constant(size / 2);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d p =
              corner + (size / n) * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
          cells.insert(CellKey(p.cast<float>(), cell));
        }
      }
    }
  }
  return cells;
}

// One sample per free cell, none twice: on geb079 (8 cm voxels) with a cell of one and of two
// voxels, where leaves of a cell or more skip the duplicate check, and with 0.2 m, where every
// sample is checked.
TEST(FreeSamplesTest, OneSamplePerFreeCell) {
  for (const double cell : {0.08, 0.16, 0.2}) {
    const std::vector<Eigen::Vector3f> samples = FreeSamples(testing::Geb079(), cell);
    std::set<uint64_t> seen;
    for (const auto& p : samples) EXPECT_TRUE(seen.insert(CellKey(p, cell)).second) << cell;
    EXPECT_EQ(seen, FreeCellsByEnumeration(testing::Geb079(), cell)) << cell;
    EXPECT_GT(samples.size(), 1000u);
  }
}

// Mean distance from each point to the next one in the vector.
double MeanStep(const std::vector<Eigen::Vector3f>& points) {
  double sum = 0;
  for (size_t i = 1; i < points.size(); ++i) sum += (points[i] - points[i - 1]).norm();
  return sum / static_cast<double>(points.size() - 1);
}

// The curve order is a permutation of the same points in which neighbours in the vector are
// neighbours in space: on geb079's occupied voxels, shuffled first, the step from one point to
// the next falls from metres to about a voxel.
TEST(MortonOrderTest, KeepsThePointsAndPutsNeighboursTogether) {
  std::vector<Eigen::Vector3f> points = OccupiedVoxelCentres(testing::Geb079());
  ASSERT_GT(points.size(), 10000u);
  std::shuffle(points.begin(), points.end(), std::mt19937(3));
  std::vector<Eigen::Vector3f> ordered = points;
  SortAlongMortonCurve(&ordered, 0.1);
  EXPECT_EQ(testing::SortedCoordinates(ordered), testing::SortedCoordinates(points));
  EXPECT_GT(MeanStep(points), 3.0);
  EXPECT_LT(MeanStep(ordered), 0.3);
  std::vector<Eigen::Vector3f> again = ordered;
  SortAlongMortonCurve(&again, 0.1);
  EXPECT_EQ(again, ordered);
}

}  // namespace
}  // namespace atlas::alignment
