#include "atlas/server/region_budget.h"

#include <gtest/gtest.h>

#include <string>

namespace atlas::server {
namespace {

alignment::Box MakeBox(double x0, double y0, double z0, double x1, double y1, double z1) {
  return alignment::Box::FromCorners(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

TEST(RegionBudgetTest, CountsTheVoxelCubesMeetingBothBoxes) {
  const alignment::Box unit = MakeBox(0, 0, 0, 1, 1, 1);
  // [0, 1] at 0.25 m meets the cubes starting at 0, 0.25, 0.5, 0.75 and 1.0 on each axis.
  EXPECT_DOUBLE_EQ(VoxelsMeeting(unit, unit, 0.25), 125.0);
  // Cut by a box inside: [0.1, 0.6] meets the cubes at 0, 0.25, 0.5.
  EXPECT_DOUBLE_EQ(VoxelsMeeting(unit, MakeBox(0.1, 0.1, 0.1, 0.6, 0.6, 0.6), 0.25), 27.0);
  EXPECT_DOUBLE_EQ(VoxelsMeeting(unit, MakeBox(2, 0, 0, 3, 1, 1), 0.25), 0.0);
  // Finer grids cost the cube of the ratio.
  EXPECT_DOUBLE_EQ(VoxelsMeeting(unit, unit, 0.125), 729.0);
}

TEST(RegionBudgetTest, HugeBoxesAreBoundedByTheOctreeKeyRange) {
  const alignment::Box huge = MakeBox(-1e6, -1e6, -1e6, 1e6, 1e6, 1e6);
  EXPECT_DOUBLE_EQ(VoxelsMeeting(huge, huge, 0.05), 65536.0 * 65536.0 * 65536.0);
}

TEST(RegionBudgetTest, OtRepliesCostMoreThanBtRepliesAndGrowWithVoxels) {
  const double bt = EncodedBytesOfDenseTree(1e6, storage::OctreeFileFormat::kBt);
  const double ot = EncodedBytesOfDenseTree(1e6, storage::OctreeFileFormat::kOt);
  EXPECT_GT(ot, 10 * bt);
  EXPECT_GT(EncodedBytesOfDenseTree(2e6, storage::OctreeFileFormat::kBt), bt);
  // A dense tree of 7 M leaves has about 1 M inner nodes of 2 bytes each in .bt.
  EXPECT_NEAR(EncodedBytesOfDenseTree(7e6, storage::OctreeFileFormat::kBt), 2e6, 1e3);
}

TEST(RegionBudgetTest, RefusalNamesTheEstimateAndTheCap) {
  RegionLimits limits;
  limits.max_voxels = 1000;
  limits.max_reply_bytes = 500;
  EXPECT_TRUE(CheckRegionLimits({1000, 500}, limits, 0.1).ok());

  const absl::Status voxels = CheckRegionLimits({2.5e6, 10}, limits, 0.1);
  EXPECT_EQ(voxels.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(voxels.message().find("2.5e+06 voxels"), std::string::npos) << voxels.message();
  EXPECT_NE(voxels.message().find("region_max_voxels (1000)"), std::string::npos);

  const absl::Status bytes = CheckRegionLimits({10, 4096}, limits, 0.1);
  EXPECT_EQ(bytes.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(bytes.message().find("4.1e+03 bytes"), std::string::npos) << bytes.message();
  EXPECT_NE(bytes.message().find("region_max_reply_bytes (500)"), std::string::npos);
}

TEST(RegionBudgetTest, GridRefusalNamesVoxelsCellsOrBytes) {
  RegionLimits limits;
  limits.max_voxels = 1000;
  limits.max_grid_cells = 100;
  limits.max_reply_bytes = 1200;
  EXPECT_DOUBLE_EQ(GridBytesPerCell(false, false), 1.0);
  EXPECT_DOUBLE_EQ(GridBytesPerCell(true, true), 10.0);
  EXPECT_TRUE(CheckGridLimits({1000, 100, 1200}, limits, 0.05).ok());
  const absl::Status voxels = CheckGridLimits({1001, 10, 10}, limits, 0.05);
  EXPECT_NE(voxels.message().find("region_max_voxels (1000)"), std::string::npos);
  const absl::Status cells = CheckGridLimits({10, 101, 10}, limits, 0.05);
  EXPECT_EQ(cells.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(cells.message().find("region_max_grid_cells (100)"), std::string::npos)
      << cells.message();
  const absl::Status bytes =
      CheckGridLimits({10, 100, GridReplyBytes(100, true, true)}, limits, 0.05);
  EXPECT_NE(bytes.message().find("region_max_reply_bytes (1200)"), std::string::npos)
      << bytes.message();
}

}  // namespace
}  // namespace atlas::server
