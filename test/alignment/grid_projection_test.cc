#include "atlas/alignment/grid_projection.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "atlas/alignment/octree_codec.h"

namespace atlas::alignment {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

Box MakeBox(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Box::FromCorners(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

absl::StatusOr<std::unique_ptr<octomap::OcTree>> ReadOctreeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return DecodeOctree(bytes.str(), OctreeFormat::kBinary);
}

// The cell the column of (x, y) falls in.
size_t CellOf(const GridFrame& frame, double x, double y) {
  const int i = static_cast<int>(std::floor((x - frame.origin_x) / frame.resolution));
  const int j = static_cast<int>(std::floor((y - frame.origin_y) / frame.resolution));
  return static_cast<size_t>(j) * frame.width + i;
}

TEST(GridFrameOfBox, TakesTheColumnsWhoseCentreIsInside) {
  // 0.1 m cells: centres at 0.05, 0.15, ...; x in [0, 1] holds 10, y in [0.06, 0.5] holds 4.
  const GridFrame frame = GridFrameOfBox(MakeBox(0, 0.06, -1, 1, 0.5, 2), 0.1);
  EXPECT_EQ(frame.width, 10);
  EXPECT_EQ(frame.height, 4);
  EXPECT_NEAR(frame.origin_x, 0.0, 1e-12);
  EXPECT_NEAR(frame.origin_y, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(frame.band_min_z, -1);
  EXPECT_DOUBLE_EQ(frame.band_max_z, 2);
  EXPECT_EQ(GridFrameOfBox(MakeBox(0.01, 0, 0, 0.04, 1, 1), 0.1).CellCount(), 0u);
}

TEST(ProjectColumns, KeepsUnknownFreeAndOccupiedApartWithinTheBand) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.55f), true);   // occupied, in the band
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.25f), false);  // free below it
  tree.updateNode(octomap::point3d(0.15f, 0.05f, 0.35f), false);  // free only
  tree.updateNode(octomap::point3d(0.25f, 0.05f, 1.95f), true);   // occupied above the band
  tree.updateNode(octomap::point3d(0.25f, 0.05f, 0.45f), false);
  const GridFrame frame = GridFrameOfBox(MakeBox(0, 0, 0, 0.4, 0.1, 1.0), 0.1);
  ASSERT_EQ(frame.CellCount(), 4u);
  absl::StatusOr<ColumnGrid> grid = ProjectColumns(tree, frame);
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->cells[0], GridCell::kOccupied);
  EXPECT_NEAR(grid->top_z[0], 0.55, 1e-6);
  EXPECT_EQ(grid->cells[1], GridCell::kFree);
  EXPECT_TRUE(std::isnan(grid->top_z[1]));
  EXPECT_EQ(grid->cells[2], GridCell::kFree);  // its occupied voxel lies above the band
  EXPECT_EQ(grid->cells[3], GridCell::kUnknown);
  EXPECT_EQ(grid->occupied_cells, 1u);
  EXPECT_EQ(grid->free_cells, 2u);
  EXPECT_EQ(grid->unknown_cells, 1u);
}

TEST(ProjectColumns, APrunedLeafCoversEveryCellOfItsFootprint) {
  octomap::OcTree tree(0.1);
  // Eight free voxels of one 0.2 m node: pruned into one leaf.
  for (float x : {0.05f, 0.15f}) {
    for (float y : {0.05f, 0.15f}) {
      for (float z : {0.05f, 0.15f}) tree.updateNode(octomap::point3d(x, y, z), false);
    }
  }
  tree.prune();
  ASSERT_EQ(tree.getNumLeafNodes(), 1u);
  const GridFrame frame = GridFrameOfBox(MakeBox(0, 0, 0, 0.3, 0.3, 0.3), 0.1);
  absl::StatusOr<ColumnGrid> grid = ProjectColumns(tree, frame);
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->free_cells, 4u);
  EXPECT_EQ(grid->unknown_cells, 5u);
  EXPECT_EQ(grid->cells[CellOf(frame, 0.15, 0.15)], GridCell::kFree);
  EXPECT_EQ(grid->cells[CellOf(frame, 0.25, 0.05)], GridCell::kUnknown);
}

TEST(ProjectColumns, RefusesAFrameThatDoesNotFitTheTree) {
  octomap::OcTree tree(0.1);
  GridFrame frame = GridFrameOfBox(MakeBox(0, 0, 0, 1, 1, 1), 0.2);
  EXPECT_EQ(ProjectColumns(tree, frame).status().code(), absl::StatusCode::kInvalidArgument);
  frame = GridFrameOfBox(MakeBox(0, 0, 0, 1, 1, 1), 0.1);
  frame.band_min_z = std::nan("");
  EXPECT_EQ(ProjectColumns(tree, frame).status().code(), absl::StatusCode::kInvalidArgument);
  frame = GridFrameOfBox(MakeBox(0.01, 0, 0, 0.04, 1, 1), 0.1);
  EXPECT_EQ(ProjectColumns(tree, frame).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ProjectColumns, StopCheckEndsTheProjection) {
  absl::StatusOr<std::unique_ptr<octomap::OcTree>> tree = ReadOctreeFile(kGeb079);
  ASSERT_TRUE(tree.ok()) << tree.status();
  double x0, y0, z0, x1, y1, z1;
  (*tree)->getMetricMin(x0, y0, z0);
  (*tree)->getMetricMax(x1, y1, z1);
  const GridFrame frame = GridFrameOfBox(MakeBox(x0, y0, z0, x1, y1, z1), (*tree)->getResolution());
  auto stopped = ProjectColumns(**tree, frame, [] { return absl::CancelledError("enough"); });
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
}

// Every cell of a real map's grid against the tree searched voxel by voxel in its column.
TEST(ProjectColumns, RealMapMatchesTheOctreeSearchedColumnByColumn) {
  absl::StatusOr<std::unique_ptr<octomap::OcTree>> loaded = ReadOctreeFile(kGeb079);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const octomap::OcTree& tree = **loaded;
  const double res = tree.getResolution();
  const Box box = MakeBox(-4, -3, 0.2, 4, 3, 1.6);
  const GridFrame frame = GridFrameOfBox(box, res);
  absl::StatusOr<ColumnGrid> grid = ProjectColumns(tree, frame);
  ASSERT_TRUE(grid.ok()) << grid.status();
  size_t occupied = 0, free = 0, mismatches = 0;
  for (int j = 0; j < frame.height; ++j) {
    for (int i = 0; i < frame.width; ++i) {
      const double x = frame.origin_x + (i + 0.5) * res, y = frame.origin_y + (j + 0.5) * res;
      GridCell expected = GridCell::kUnknown;
      for (int k = static_cast<int>(std::ceil(box.min.z() / res - 0.5));
           k <= std::floor(box.max.z() / res - 0.5); ++k) {
        const octomap::OcTreeNode* node = tree.search(x, y, (k + 0.5) * res);
        if (node == nullptr) continue;
        if (tree.isNodeOccupied(node)) {
          expected = GridCell::kOccupied;
          break;
        }
        expected = GridCell::kFree;
      }
      occupied += expected == GridCell::kOccupied;
      free += expected == GridCell::kFree;
      mismatches += grid->cells[static_cast<size_t>(j) * frame.width + i] != expected;
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(grid->occupied_cells, occupied);
  EXPECT_EQ(grid->free_cells, free);
  // A room-sized box of a building: walls, free floor space and some unseen space.
  EXPECT_GT(occupied, frame.CellCount() / 50);
  EXPECT_GT(free, frame.CellCount() / 10);
  EXPECT_GT(grid->unknown_cells, 0u);
}

}  // namespace
}  // namespace atlas::alignment
