#include "point_to_plane_icp.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "map_cloud.h"
#include "yaw_test_util.h"

namespace atlas::alignment {
namespace {

using testing::CropPoints;
using testing::Geb079;
using testing::MakePose;
using testing::Move;

struct Problem {
  std::vector<Eigen::Vector3f> target, normals, source;
};

// Target: a geb079 crop; source: a smaller crop of it moved by `T_source_target`.
Problem MakeProblem(const Transform& T_source_target) {
  const std::vector<Eigen::Vector3f> occupied = OccupiedVoxelCentres(Geb079());
  Problem problem;
  problem.target = VoxelDownsample(CropPoints(occupied, testing::GebSceneBox()), 0.1);
  problem.normals = EstimateNormals(problem.target, 0.25, 5, 2);
  const Box part = Box::FromCorners(Eigen::Vector3d(2, -7.6, -0.5), Eigen::Vector3d(14, 7.5, 3));
  problem.source = Move(VoxelDownsample(CropPoints(occupied, part), 0.1), T_source_target);
  return problem;
}

class IcpConvergenceTest : public ::testing::TestWithParam<Transform> {};

// From the errors the yaw search leaves (a yaw step, a cell, a height bin, a residual tilt),
// ICP converges to the truth.
TEST_P(IcpConvergenceTest, ConvergesFromAPerturbedStart) {
  const Transform T_source_target = MakePose(90.0, 1.0, -2.0, Eigen::Vector3d(3.0, -4.0, 0.2));
  const Problem problem = MakeProblem(T_source_target);
  const Transform truth = T_source_target.inverse();  // T_target_source
  const Transform initial = GetParam() * truth;
  const PointToPlaneIcp icp(IcpParams{}, problem.target, problem.normals, 0.1);
  const IcpResult result = icp.Align(problem.source, initial);
  ASSERT_TRUE(result.ok);
  EXPECT_LT(RotationErrorDeg(result.T_target_source, truth), 0.2);
  EXPECT_LT(TranslationError(result.T_target_source, truth), 0.03);
  EXPECT_GT(result.correspondences, 1000);
  const IcpResult fine = icp.RefineFine(problem.source, result.T_target_source);
  ASSERT_TRUE(fine.ok);
  EXPECT_LT(TranslationError(fine.T_target_source, truth), 0.03);
}

INSTANTIATE_TEST_SUITE_P(
    Perturbations, IcpConvergenceTest,
    ::testing::Values(MakePose(2.0, 0.0, 0.0, Eigen::Vector3d(0.2, -0.15, 0.1)),
                      MakePose(-1.5, 1.0, -1.0, Eigen::Vector3d(-0.25, 0.2, -0.15)),
                      MakePose(0.0, 0.0, 0.0, Eigen::Vector3d(0.0, 0.0, 0.2))));

// Outdoor maps lie up to hundreds of metres from their frame origin. A rotation linearised about
// the origin is then almost a translation, and ICP used to settle about 0.7 deg tilted (metres
// of error at the origin, none visible in the overlap). The same crop moved 200 m away must
// converge as well as at home.
TEST(IcpConvergenceFarTest, FarFromTheOriginConvergesAsAtHome) {
  const Transform T_source_target = MakePose(90.0, 1.0, -2.0, Eigen::Vector3d(3.0, -4.0, 0.2));
  Problem problem = MakeProblem(T_source_target);
  Transform far = Transform::Identity();
  far.translation() = Eigen::Vector3d(120.0, 160.0, 0.0);
  problem.target = Move(problem.target, far);
  const Transform truth = far * T_source_target.inverse();
  // Perturbed about the source frame (the crop is near its own origin).
  const Transform initial = truth * MakePose(2.0, 0.0, 0.0, Eigen::Vector3d(0.2, -0.15, 0.3));
  const PointToPlaneIcp icp(IcpParams{}, problem.target, problem.normals, 0.1);
  const IcpResult result = icp.Align(problem.source, initial);
  ASSERT_TRUE(result.ok);
  EXPECT_LT(RotationErrorDeg(result.T_target_source, truth), 0.1);
  EXPECT_LT(TranslationError(result.T_target_source, truth), 0.1);
}

// The pipeline runs the levels in two steps on a source sampled once for all its hypotheses;
// together the steps are Align().
TEST(IcpStepsTest, CoarseThenFinestIsAlign) {
  const Transform T_source_target = MakePose(90.0, 1.0, -2.0, Eigen::Vector3d(3.0, -4.0, 0.2));
  const Problem problem = MakeProblem(T_source_target);
  const Transform initial =
      MakePose(2.0, 0.0, 0.0, Eigen::Vector3d(0.2, -0.15, 0.1)) * T_source_target.inverse();
  const PointToPlaneIcp icp(IcpParams{}, problem.target, problem.normals, 0.1);
  ASSERT_EQ(icp.levels(), 3u);
  const IcpSource sampled = icp.SampleSource(problem.source);
  const IcpResult coarse = icp.AlignCoarse(sampled, initial);
  ASSERT_TRUE(coarse.ok);
  const IcpResult stepped = icp.AlignFinest(sampled, coarse);
  const IcpResult whole = icp.Align(problem.source, initial);
  ASSERT_TRUE(stepped.ok);
  EXPECT_TRUE(stepped.T_target_source.isApprox(whole.T_target_source, 1e-12));
  EXPECT_EQ(stepped.iterations, whole.iterations);
  EXPECT_GT(stepped.iterations, coarse.iterations);
  EXPECT_EQ(stepped.correspondences, whole.correspondences);
}

// Each level's source: the finest holds max_points, each coarser level half of the next finer
// one's points (a random half: the same shuffle's prefix), and every set is in curve order.
TEST(IcpStepsTest, SourceLevelsHalveAndNest) {
  const Problem problem = MakeProblem(MakePose(0.0, 0.0, 0.0, Eigen::Vector3d::Zero()));
  IcpParams params;
  params.max_points = 4000;
  const PointToPlaneIcp icp(params, problem.target, problem.normals, 0.1);
  ASSERT_GT(problem.source.size(), 4000u);
  const IcpSource sampled = icp.SampleSource(problem.source);
  ASSERT_EQ(sampled.levels.size(), icp.levels());
  EXPECT_EQ(sampled.levels.back().size(), 4000u);
  for (size_t l = 0; l + 1 < sampled.levels.size(); ++l) {
    EXPECT_EQ(sampled.levels[l].size(), sampled.levels[l + 1].size() / 2);
    auto finer = testing::SortedCoordinates(sampled.levels[l + 1]);
    for (const auto& p : testing::SortedCoordinates(sampled.levels[l])) {
      EXPECT_TRUE(std::binary_search(finer.begin(), finer.end(), p));
    }
  }
  std::vector<Eigen::Vector3f> ordered = sampled.levels.back();
  SortAlongMortonCurve(&ordered, 0.1);
  EXPECT_EQ(ordered, sampled.levels.back());
}

TEST(IcpEdgeTest, NoOverlapReportsFailure) {
  const Problem problem = MakeProblem(Transform::Identity());
  const PointToPlaneIcp icp(IcpParams{}, problem.target, problem.normals, 0.1);
  Transform far = Transform::Identity();
  far.translation() = Eigen::Vector3d(500, 0, 0);
  EXPECT_FALSE(icp.Align(problem.source, far).ok);
}

// A grid of points on the plane through `origin` spanned by `u` and `v` (metres), with normal
// u x v.
void AddPlane(const Eigen::Vector3f& origin, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
              int nu, int nv, double step, std::vector<Eigen::Vector3f>* points,
              std::vector<Eigen::Vector3f>* normals) {
  const Eigen::Vector3f n = u.cross(v).normalized();
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      points->push_back(origin + static_cast<float>(i * step) * u +
                        static_cast<float>(j * step) * v);
      normals->push_back(n);
    }
  }
}

double ConstraintRatio(const IcpResult& result) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(result.translation_information);
  return eig.eigenvalues()(0) / eig.eigenvalues()(2);
}

// The translational information says which directions the matched surfaces pin down: a single
// wall leaves the two in-plane directions free, a corner (two walls and a floor) none.
TEST(IcpConstraintTest, SingleWallIsUnconstrainedCornerIsNot) {
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(),
                        z = Eigen::Vector3f::UnitZ();
  std::vector<Eigen::Vector3f> wall, wall_normals;
  AddPlane(Eigen::Vector3f::Zero(), y, z, 60, 25, 0.1, &wall, &wall_normals);  // x = 0
  std::vector<Eigen::Vector3f> corner = wall, corner_normals = wall_normals;
  AddPlane(Eigen::Vector3f(0, 0, 0), z, x, 25, 60, 0.1, &corner, &corner_normals);  // y = 0
  AddPlane(Eigen::Vector3f(0, 0, 0), x, y, 60, 60, 0.1, &corner, &corner_normals);  // z = 0
  Transform shift = Transform::Identity();
  shift.translation() = Eigen::Vector3d(0.03, 0.02, 0.01);

  const PointToPlaneIcp wall_icp(IcpParams{}, wall, wall_normals, 0.1);
  const IcpResult on_wall = wall_icp.Align(wall, shift);
  ASSERT_TRUE(on_wall.ok);
  EXPECT_NEAR(on_wall.translation_information.trace(), 1.0, 1e-6);
  EXPECT_LT(ConstraintRatio(on_wall), 1e-3);

  const PointToPlaneIcp corner_icp(IcpParams{}, corner, corner_normals, 0.1);
  const IcpResult on_corner = corner_icp.Align(corner, shift);
  ASSERT_TRUE(on_corner.ok);
  EXPECT_GT(ConstraintRatio(on_corner), 0.2);
  EXPECT_LT(TranslationError(on_corner.T_target_source, Transform::Identity()), 0.01);
}

TEST(PointHashTest, FindsTheNearestWithinRadius) {
  const std::vector<Eigen::Vector3f> points = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0),
                                               Eigen::Vector3f(0.24f, 0.1f, 0)};
  const PointHash hash(points, 0.6);  // radius 0.3
  float d2 = 0;
  EXPECT_EQ(hash.Nearest(Eigen::Vector3f(0.2f, 0.1f, 0.0f), &d2), 2);
  EXPECT_NEAR(d2, 0.04f * 0.04f, 1e-6);
  EXPECT_EQ(hash.Nearest(Eigen::Vector3f(0.75f, 0.0f, 0.0f), &d2), 1);
  EXPECT_EQ(hash.Nearest(Eigen::Vector3f(0.6f, 0.5f, 0.0f), &d2), -1);
}

}  // namespace
}  // namespace atlas::alignment
