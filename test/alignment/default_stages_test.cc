#include "default_stages.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <memory>

#include "atlas/alignment/yaw_search_params.h"
#include "yaw_map.h"

namespace atlas::alignment {
namespace {

// A 6 x 4 x 2 m room (floor and four walls) at `resolution`, free inside.
std::unique_ptr<octomap::OcTree> Room(double resolution) {
  auto tree = std::make_unique<octomap::OcTree>(resolution);
  const double r = resolution;
  for (double x = 0; x <= 6.0; x += r) {
    for (double y = 0; y <= 4.0; y += r) {
      for (double z = 0; z <= 2.0; z += r) {
        const bool wall = x < r || x > 6.0 - r || y < r || y > 4.0 - r || z < r;
        tree->updateNode(octomap::point3d(x, y, z), wall);
      }
    }
  }
  return tree;
}

std::unique_ptr<YawMap> Prepared(const octomap::OcTree& tree, const YawSearchParams& params,
                                 const PipelineContext& context) {
  auto map = PrepareYawMap(tree, params, 1, context, nullptr);
  EXPECT_TRUE(map.ok()) << map.status();
  return map.ok() ? std::move(*map) : nullptr;
}

Eigen::Isometry3d Shifted(double dx) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = dx;
  return T;
}

// Two hypotheses 1.5 m apart are one pose on 20 cm maps (ten voxels make 2 m), two on 5 cm maps
// (the 1 m floor decides); a turn beyond the rotation threshold is distinct on both.
TEST(DefaultPairTest, DistinctPosesScaleWithTheCoarserMapsVoxels) {
  const YawSearchParams params;
  const PipelineContext context(60.0, 1, nullptr);
  for (const double resolution : {0.2, 0.05}) {
    const auto tree = Room(resolution);
    const auto scene = Prepared(*tree, params, context);
    const auto model = Prepared(*tree, params, context);
    ASSERT_TRUE(scene && model);
    const DefaultPair pair(*scene, *model, params, context);
    const bool coarse = resolution > 0.1;
    EXPECT_EQ(pair.SamePose(Shifted(0.0), Shifted(1.5)), coarse) << resolution;
    EXPECT_FALSE(pair.SamePose(Shifted(0.0), Shifted(2.5))) << resolution;
    Eigen::Isometry3d turned = Eigen::Isometry3d::Identity();
    turned.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_FALSE(pair.SamePose(Eigen::Isometry3d::Identity(), turned)) << resolution;
  }
}

}  // namespace
}  // namespace atlas::alignment
