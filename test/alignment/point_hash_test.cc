#include "point_hash.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "yaw_search.h"

namespace atlas::alignment {
namespace {

std::vector<Eigen::Vector3f> RandomPoints(size_t n, float extent, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  return points;
}

// The brute-force nearest point within `radius`, or -1.
int BruteNearest(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q,
                 float radius) {
  int best = -1;
  float best_d2 = radius * radius;
  for (size_t i = 0; i < points.size(); ++i) {
    const float d2 = (points[i] - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// Queries anywhere (negative coordinates and cell borders included) give the brute-force answer.
TEST(PointHashTest, NearestMatchesBruteForce) {
  const std::vector<Eigen::Vector3f> points = RandomPoints(3000, 2.0f, 7);
  const PointHash hash(points, 0.3);  // radius 0.15
  const std::vector<Eigen::Vector3f> queries = RandomPoints(2000, 2.2f, 8);
  for (const auto& q : queries) {
    float d2 = 0;
    ASSERT_EQ(hash.Nearest(q, &d2), BruteNearest(points, q, 0.15f)) << q.transpose();
  }
}

// Every point within the radius is among the candidates of the query's cell.
TEST(PointHashTest, CandidatesHoldEveryPointWithinTheRadius) {
  const std::vector<Eigen::Vector3f> points = RandomPoints(2000, 1.5f, 9);
  const PointHash hash(points, 0.5);  // radius 0.25
  for (const auto& q : RandomPoints(300, 1.6f, 10)) {
    std::vector<char> seen(points.size(), 0);
    hash.ForEachCandidate(q, [&](uint32_t k) { seen[k] = 1; });
    for (size_t i = 0; i < points.size(); ++i) {
      if ((points[i] - q).norm() <= 0.25f) {
        ASSERT_TRUE(seen[i]) << i;
      }
    }
  }
}

TEST(PointHashTest, EmptySetFindsNothing) {
  const std::vector<Eigen::Vector3f> none;
  const PointHash hash(none, 0.2);
  float d2 = 0;
  EXPECT_EQ(hash.Nearest(Eigen::Vector3f::Zero(), &d2), -1);
}

// Free columns keep every sample's weight and put each column at its samples' centre of mass.
TEST(FreeColumnsTest, KeepTheSampleCountAndTheCentre) {
  const std::vector<Eigen::Vector3f> samples = {
      {0.02f, 0.02f, 0.0f}, {0.06f, 0.02f, 1.0f}, {0.02f, 0.06f, 2.0f}, {1.05f, 1.05f, 0.5f}};
  const std::vector<Eigen::Vector3f> columns = FreeColumns(samples, 0.2);  // 0.1 m columns
  ASSERT_EQ(columns.size(), 2u);
  float total = 0;
  for (const auto& c : columns) total += c.z();
  EXPECT_FLOAT_EQ(total, 4.0f);
  EXPECT_NEAR(columns[0].x(), (0.02f + 0.06f + 0.02f) / 3, 1e-6);
  EXPECT_FLOAT_EQ(columns[0].z(), 3.0f);
}

}  // namespace
}  // namespace atlas::alignment
