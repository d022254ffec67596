#include "atlas/alignment/region_builder.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "atlas/alignment/octree_codec.h"

namespace atlas::alignment {
namespace {

Transform MakeTransform(double yaw_deg, double roll_deg, const Eigen::Vector3d& t) {
  Transform T = Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(roll_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

octomap::OcTree SmallTree(double res, const Eigen::Vector3d& p, float value) {
  octomap::OcTree tree(res);
  tree.setNodeValue(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
                    value);
  return tree;
}

TEST(RegionBuilderTest, InvalidBoxIsNamed) {
  const octomap::OcTree tree = SmallTree(0.1, Eigen::Vector3d::Zero(), 1.0f);
  const std::vector<RegionPart> parts{{"a", &tree, Transform::Identity()}};
  Box box = Box::FromCorners(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 1));
  auto region = BuildRegion(parts, box);
  ASSERT_FALSE(region.ok());
  EXPECT_EQ(region.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(region.status().message(), "box min > max on y");
  box = Box::FromCorners(Eigen::Vector3d(0, 0, std::nan("")), Eigen::Vector3d(1, 1, 1));
  region = BuildRegion(parts, box);
  ASSERT_FALSE(region.ok());
  EXPECT_EQ(region.status().message(), "box has NaN");
  box = Box::FromCorners(Eigen::Vector3d::Zero(),
                         Eigen::Vector3d(1, std::numeric_limits<double>::infinity(), 1));
  EXPECT_EQ(BuildRegion(parts, box).status().code(), absl::StatusCode::kInvalidArgument);
  RegionParams params;
  params.resolution = -0.1;
  box = Box::FromCorners(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  EXPECT_EQ(BuildRegion(parts, box, params).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RegionBuilderTest, BoxMissingEverythingGivesEmptyTree) {
  const octomap::OcTree fine = SmallTree(0.05, Eigen::Vector3d::Zero(), 1.0f);
  const octomap::OcTree coarse = SmallTree(0.2, Eigen::Vector3d(1, 0, 0), 1.0f);
  const std::vector<RegionPart> parts{{"fine", &fine, Transform::Identity()},
                                      {"coarse", &coarse, Transform::Identity()}};
  const Box box = Box::FromCorners(Eigen::Vector3d(10, 10, 10), Eigen::Vector3d(12, 12, 12));
  auto region = BuildRegion(parts, box);
  ASSERT_TRUE(region.ok()) << region.status();
  ASSERT_NE(region->tree, nullptr);
  EXPECT_EQ(region->tree->size(), 0u);
  EXPECT_TRUE(region->used_parts.empty());
  EXPECT_DOUBLE_EQ(region->tree->getResolution(), 0.05);
}

TEST(RegionBuilderTest, UsesOnlyPartsMeetingTheBoxAndFusesThem) {
  const octomap::OcTree a = SmallTree(0.1, Eigen::Vector3d(0.05, 0.05, 0.05), 1.0f);
  const octomap::OcTree b = SmallTree(0.1, Eigen::Vector3d(0.05, 0.05, 0.05), 0.5f);
  const octomap::OcTree far = SmallTree(0.05, Eigen::Vector3d(0.05, 0.05, 0.05), 1.0f);
  Transform T_b = Transform::Identity();
  T_b.translation() = Eigen::Vector3d(0.2, 0, 0);  // b's voxel lands at x in [0.2, 0.3)
  Transform T_far = Transform::Identity();
  T_far.translation() = Eigen::Vector3d(30, 0, 0);
  const std::vector<RegionPart> parts{
      {"a", &a, Transform::Identity()}, {"b", &b, T_b}, {"far", &far, T_far}};
  const Box box = Box::FromCorners(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  auto region = BuildRegion(parts, box);
  ASSERT_TRUE(region.ok()) << region.status();
  EXPECT_EQ(region->used_parts, (std::vector<std::string>{"a", "b"}));
  EXPECT_DOUBLE_EQ(region->tree->getResolution(), 0.1);  // finest used part, not "far"
  const octomap::OcTreeNode* va = region->tree->search(0.05, 0.05, 0.05);
  const octomap::OcTreeNode* vb = region->tree->search(0.25, 0.05, 0.05);
  ASSERT_NE(va, nullptr);
  ASSERT_NE(vb, nullptr);
  EXPECT_FLOAT_EQ(va->getLogOdds(), 1.0f);
  EXPECT_FLOAT_EQ(vb->getLogOdds(), 0.5f);
  EXPECT_EQ(region->tree->getNumLeafNodes(), 2u);

  // Overlapping parts fuse: a twice at the same place adds the log-odds.
  const std::vector<RegionPart> twice{{"a1", &a, Transform::Identity()},
                                      {"a2", &a, Transform::Identity()}};
  auto fused = BuildRegion(twice, box);
  ASSERT_TRUE(fused.ok());
  EXPECT_FLOAT_EQ(fused->tree->search(0.05, 0.05, 0.05)->getLogOdds(), 2.0f);
}

// ---- crops of geb079 moved by known transforms ----------------------------------------------

class RegionGeb079Test : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ifstream in(ATLAS_TEST_DATA_DIR "/geb079.bt", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto tree = DecodeOctree(bytes, OctreeFormat::kBinary);
    ASSERT_TRUE(tree.ok()) << tree.status();
    map_ = std::move(*tree);
    bounds_ = Summarize(*map_).known_bounds;
    res_ = map_->getResolution();
  }

  // A crop of the map (map frame) moved into its own submap frame: tree_submap and
  // T_map_submap, as a robot would upload it.
  RegionPart MakePart(const std::string& name, const Box& crop_map, const Transform& T_submap_map) {
    OctreeTransformParams crop;
    crop.crop_dst = &crop_map;
    auto cut = TransformOctree(*map_, Transform::Identity(), crop);
    submaps_.push_back(TransformOctree(*cut, T_submap_map));
    return RegionPart{name, submaps_.back().get(), T_submap_map.inverse()};
  }

  // Class of the map voxel with centre p: 1 occupied, -1 free, 0 unknown.
  static int ClassAt(const octomap::OcTree& tree, const Eigen::Vector3d& p) {
    const octomap::OcTreeNode* node = tree.search(
        static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (node == nullptr) return 0;
    return tree.isNodeOccupied(node) ? 1 : -1;
  }

  std::unique_ptr<octomap::OcTree> map_;
  std::vector<std::unique_ptr<octomap::OcTree>> submaps_;
  Box bounds_;
  double res_ = 0.0;
};

TEST_F(RegionGeb079Test, QuarterTurnCropsRebuildTheMapVoxelByVoxel) {
  const Eigen::Vector3d c = bounds_.Center();
  // Two crops overlapping by 1 m, each moved by a transform that maps voxels onto voxels.
  const Box left = Box::FromCorners(Eigen::Vector3d(c.x() - 8, c.y() - 6, bounds_.min.z()),
                                    Eigen::Vector3d(c.x() + 0.5, c.y() + 6, bounds_.max.z()));
  const Box right = Box::FromCorners(Eigen::Vector3d(c.x() - 0.5, c.y() - 6, bounds_.min.z()),
                                     Eigen::Vector3d(c.x() + 8, c.y() + 6, bounds_.max.z()));
  const std::vector<RegionPart> parts{
      MakePart("left", left, MakeTransform(90, 0, Eigen::Vector3d(10 * res_, -3 * res_, 0))),
      MakePart("right", right, MakeTransform(180, 0, Eigen::Vector3d(-7 * res_, 0, 2 * res_)))};
  const Box box = Box::FromCorners(Eigen::Vector3d(c.x() - 6, c.y() - 4, bounds_.min.z()),
                                   Eigen::Vector3d(c.x() + 6, c.y() + 4, bounds_.max.z()));
  for (MergeMethod merge : {MergeMethod::kDepthAware, MergeMethod::kFast}) {
    RegionParams params;
    params.merge = merge;
    auto region = BuildRegion(parts, box, params);
    ASSERT_TRUE(region.ok()) << region.status();
    EXPECT_EQ(region->used_parts.size(), 2u);
    size_t checked = 0, mismatched = 0;
    const double step = res_;
    for (double z = bounds_.min.z() + step / 2; z < bounds_.max.z(); z += step) {
      for (double y = box.min.y() + step / 2; y < box.max.y(); y += step) {
        for (double x = box.min.x() + step / 2; x < box.max.x(); x += step) {
          const Eigen::Vector3d p(x, y, z);
          const int expected = ClassAt(*map_, p);
          const int got = ClassAt(*region->tree, p);
          if (expected != 0) ++checked;
          if (expected != got) ++mismatched;
        }
      }
    }
    EXPECT_GT(checked, 10000u);
    EXPECT_EQ(mismatched, 0u);
    // The region's node count is right (the codec checks it against the data on decode).
    EXPECT_EQ(region->tree->size(), region->tree->calcNumNodes());
    for (OctreeFormat format : {OctreeFormat::kBinary, OctreeFormat::kFull}) {
      auto decoded = DecodeOctree(EncodeOctree(*region->tree, format), format);
      ASSERT_TRUE(decoded.ok()) << decoded.status();
      EXPECT_EQ((*decoded)->getNumLeafNodes(), region->tree->getNumLeafNodes());
    }
    // Nothing outside the box.
    const Box grown = Box::FromCorners(box.min.array() - res_, box.max.array() + res_);
    for (auto it = region->tree->begin_leafs(); it != region->tree->end_leafs(); ++it) {
      ASSERT_TRUE(grown.Contains(Eigen::Vector3d(it.getX(), it.getY(), it.getZ())));
    }
  }
}

TEST_F(RegionGeb079Test, ArbitraryTransformsKeepOccupiedAndFreeWithinOneVoxel) {
  const Eigen::Vector3d c = bounds_.Center();
  const Box west = Box::FromCorners(Eigen::Vector3d(c.x() - 7, c.y() - 5, bounds_.min.z()),
                                    Eigen::Vector3d(c.x() + 1, c.y() + 5, bounds_.max.z()));
  const Box east = Box::FromCorners(Eigen::Vector3d(c.x() - 1, c.y() - 5, bounds_.min.z()),
                                    Eigen::Vector3d(c.x() + 7, c.y() + 5, bounds_.max.z()));
  const std::vector<RegionPart> parts{
      MakePart("west", west, MakeTransform(27, 2, Eigen::Vector3d(3.21, -1.7, 0.13))),
      MakePart("east", east, MakeTransform(-113, -1, Eigen::Vector3d(-0.37, 5.5, -0.2)))};
  const Box box = Box::FromCorners(Eigen::Vector3d(c.x() - 5, c.y() - 3, bounds_.min.z()),
                                   Eigen::Vector3d(c.x() + 5, c.y() + 3, bounds_.max.z()));
  for (TransformMethod method : {TransformMethod::kFast, TransformMethod::kExact}) {
    RegionParams params;
    params.transform = method;
    auto region = BuildRegion(parts, box, params);
    ASSERT_TRUE(region.ok()) << region.status();
    auto near_class = [&](const octomap::OcTree& tree, const Eigen::Vector3d& p, int cls) {
      for (int n = 0; n < 27; ++n) {
        const Eigen::Vector3d q = p + res_ * Eigen::Vector3d(n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1);
        if (ClassAt(tree, q) == cls) return true;
      }
      return false;
    };
    size_t occupied = 0, occupied_near = 0, free = 0, free_kept = 0, free_lost_far = 0;
    for (double z = box.min.z() + 1.5 * res_; z < box.max.z() - res_; z += res_) {
      for (double y = box.min.y() + 1.5 * res_; y < box.max.y() - res_; y += res_) {
        for (double x = box.min.x() + 1.5 * res_; x < box.max.x() - res_; x += res_) {
          const Eigen::Vector3d p(x, y, z);
          const int expected = ClassAt(*map_, p);
          if (expected == 1) {
            ++occupied;
            if (near_class(*region->tree, p, 1)) ++occupied_near;
          } else if (expected == -1) {
            ++free;
            if (ClassAt(*region->tree, p) == -1) {
              ++free_kept;
            } else if (!near_class(*map_, p, 1)) {
              ++free_lost_far;  // lost although no wall of the map is within one voxel
            }
          }
        }
      }
    }
    SCOPED_TRACE(method == TransformMethod::kFast ? "fast" : "exact");
    ASSERT_GT(occupied, 1000u);
    ASSERT_GT(free, 10000u);
    // Occupied stays occupied within one voxel; free stays free except within one voxel of a
    // wall (the fast method lets a wall win a voxel it shares with free space).
    EXPECT_GT(static_cast<double>(occupied_near) / occupied, 0.99);
    EXPECT_LT(static_cast<double>(free_lost_far) / free, 0.001);
    EXPECT_GT(static_cast<double>(free_kept) / free, 0.8);
    std::printf("%s: occupied %zu near %zu, free %zu kept %zu lost far %zu\n",
                method == TransformMethod::kFast ? "fast" : "exact", occupied, occupied_near, free,
                free_kept, free_lost_far);
  }
}

// ---- placed parts (the warm path) ---------------------------------------------------------

// Voxels of `box` at `res` where one tree is known and the other not, or both are known with
// different log-odds.
size_t CountVoxelMismatches(const octomap::OcTree& a, const octomap::OcTree& b, const Box& box,
                            double res, size_t* known) {
  size_t mismatched = 0;
  *known = 0;
  for (double z = box.min.z() + res / 2; z < box.max.z(); z += res) {
    for (double y = box.min.y() + res / 2; y < box.max.y(); y += res) {
      for (double x = box.min.x() + res / 2; x < box.max.x(); x += res) {
        const octomap::OcTreeNode* na = a.search(x, y, z);
        const octomap::OcTreeNode* nb = b.search(x, y, z);
        if (na != nullptr) ++*known;
        if ((na == nullptr) != (nb == nullptr) ||
            (na != nullptr && na->getLogOdds() != nb->getLogOdds())) {
          ++mismatched;
        }
      }
    }
  }
  return mismatched;
}

TEST_F(RegionGeb079Test, PlacedPartsGiveTheSameVoxelsAsSubmaps) {
  const Eigen::Vector3d c = bounds_.Center();
  const Box west = Box::FromCorners(Eigen::Vector3d(c.x() - 7, c.y() - 5, bounds_.min.z()),
                                    Eigen::Vector3d(c.x() + 1, c.y() + 5, bounds_.max.z()));
  const Box east = Box::FromCorners(Eigen::Vector3d(c.x() - 1, c.y() - 5, bounds_.min.z()),
                                    Eigen::Vector3d(c.x() + 7, c.y() + 5, bounds_.max.z()));
  const Box middle = Box::FromCorners(Eigen::Vector3d(c.x() - 3, c.y() - 2, bounds_.min.z()),
                                      Eigen::Vector3d(c.x() + 3, c.y() + 2, bounds_.max.z()));
  const std::vector<RegionPart> parts{
      MakePart("west", west, MakeTransform(27, 2, Eigen::Vector3d(3.21, -1.7, 0.13))),
      MakePart("east", east, MakeTransform(-113, -1, Eigen::Vector3d(-0.37, 5.5, -0.2))),
      MakePart("turned", middle, MakeTransform(90, 0, Eigen::Vector3d(10 * res_, -3 * res_, 0)))};
  // A box whose faces cut the map (and its pruned free space) off the node grid.
  const Box box = Box::FromCorners(Eigen::Vector3d(c.x() - 4.37, c.y() - 2.91, 0.33),
                                   Eigen::Vector3d(c.x() + 4.12, c.y() + 3.03, 1.71));
  for (TransformMethod method : {TransformMethod::kFast, TransformMethod::kExact}) {
    SCOPED_TRACE(method == TransformMethod::kFast ? "fast" : "exact");
    std::vector<std::unique_ptr<octomap::OcTree>> placed;
    std::vector<RegionPart> placed_parts;
    for (const RegionPart& part : parts) {
      auto tree = PlaceSubmap(*part.tree, part.T_region_submap, res_, method);
      ASSERT_TRUE(tree.ok()) << tree.status();
      placed.push_back(std::move(*tree));
      placed_parts.push_back({part.name, placed.back().get(), Transform::Identity()});
    }
    for (int threads : {1, 2}) {
      SCOPED_TRACE(threads);
      RegionParams params;
      params.transform = method;
      params.threads = threads;
      // The same grouping of the parts on both paths, so the same clamped sums bit for bit.
      auto cold = BuildRegion(parts, box, params);
      ASSERT_TRUE(cold.ok()) << cold.status();
      auto warm = BuildRegion(placed_parts, box, params);
      ASSERT_TRUE(warm.ok()) << warm.status();
      EXPECT_EQ(warm->used_parts, cold->used_parts);
      EXPECT_DOUBLE_EQ(warm->tree->getResolution(), res_);
      size_t known = 0;
      const size_t mismatched = CountVoxelMismatches(*cold->tree, *warm->tree, box, res_, &known);
      EXPECT_GT(known, 50000u);
      EXPECT_EQ(mismatched, 0u);
      // Pruned as the cold result (not flattened), node count right, nothing outside the box.
      EXPECT_EQ(warm->tree->getNumLeafNodes(), cold->tree->getNumLeafNodes());
      EXPECT_EQ(warm->tree->size(), warm->tree->calcNumNodes());
      const Box grown = Box::FromCorners(box.min.array() - res_, box.max.array() + res_);
      for (auto it = warm->tree->begin_leafs(); it != warm->tree->end_leafs(); ++it) {
        ASSERT_TRUE(grown.Contains(Eigen::Vector3d(it.getX(), it.getY(), it.getZ())));
      }
    }
  }
}

octomap::OcTreeKey Key(int x, int y, int z) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(x), static_cast<octomap::key_type>(y),
                            static_cast<octomap::key_type>(z));
}

// A tree holding a cube of 16^3 voxels at `value` (keys [base, base + 16) per axis), pruned.
octomap::OcTree PrunedCube(double res, int base, float value) {
  octomap::OcTree tree(res);
  for (int z = 0; z < 16; ++z) {
    for (int y = 0; y < 16; ++y) {
      for (int x = 0; x < 16; ++x) tree.setNodeValue(Key(base + x, base + y, base + z), value);
    }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

TEST(RegionBuilderTest, BoxCuttingPrunedLeavesKeepsExactlyTheInsideVolume) {
  const double res = 0.1;
  const int base = 32768;  // the cube spans [0, 1.6) m on each axis
  const octomap::OcTree cube = PrunedCube(res, base, 1.0f);
  ASSERT_EQ(cube.getNumLeafNodes(), 1u);
  const octomap::OcTree shifted = PrunedCube(res, base + 8, 0.5f);  // [0.8, 2.4) m
  ASSERT_EQ(shifted.getNumLeafNodes(), 8u);  // not aligned to a 16-voxel node
  const std::vector<RegionPart> parts{{"cube", &cube, Transform::Identity()},
                                      {"shifted", &shifted, Transform::Identity()}};
  // Centres inside the box: keys 3..12 on x (0.33 .. 1.27 m), -50..10 on y, 5..19 on z.
  const Box box =
      Box::FromCorners(Eigen::Vector3d(0.33, -5.0, 0.52), Eigen::Vector3d(1.27, 1.06, 1.99));
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    RegionParams params;
    params.threads = threads;
    auto region = BuildRegion(parts, box, params);
    ASSERT_TRUE(region.ok()) << region.status();
    const octomap::OcTree& tree = *region->tree;
    double volume = 0.0;  // in voxels
    for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
      volume += std::pow(std::round(it.getSize() / res), 3);
    }
    size_t inside = 0;
    for (int z = -2; z < 26; ++z) {
      for (int y = -2; y < 26; ++y) {
        for (int x = -2; x < 26; ++x) {
          const octomap::OcTreeNode* node = tree.search(Key(base + x, base + y, base + z));
          const bool in_box = x >= 3 && x <= 12 && y <= 10 && z >= 5 && z <= 19;
          const bool in_cube = x >= 0 && y >= 0 && z >= 0 && x < 16 && y < 16 && z < 16;
          const bool in_shifted = x >= 8 && y >= 8 && z >= 8 && x < 24 && y < 24 && z < 24;
          if (!in_box || (!in_cube && !in_shifted)) {
            EXPECT_EQ(node, nullptr) << x << " " << y << " " << z;
            continue;
          }
          ++inside;
          ASSERT_NE(node, nullptr) << x << " " << y << " " << z;
          const float expected = (in_cube ? 1.0f : 0.0f) + (in_shifted ? 0.5f : 0.0f);
          EXPECT_FLOAT_EQ(node->getLogOdds(), expected) << x << " " << y << " " << z;
        }
      }
    }
    // Exactly the inside volume, held by coarse leaves where they fit (not flattened).
    EXPECT_EQ(inside, 1270u);
    EXPECT_DOUBLE_EQ(volume, static_cast<double>(inside));
    EXPECT_LT(tree.getNumLeafNodes(), inside / 2);
    EXPECT_EQ(tree.size(), tree.calcNumNodes());
  }
}

TEST(RegionBuilderTest, PlacedPartWithNothingInsideTheBoxGivesAnEmptyTree) {
  // Two voxels far apart: the part's bounds meet the box, none of its leaves does.
  octomap::OcTree tree(0.1);
  tree.setNodeValue(0.05f, 0.05f, 0.05f, 1.0f);
  tree.setNodeValue(5.05f, 5.05f, 5.05f, 1.0f);
  const std::vector<RegionPart> parts{{"sparse", &tree, Transform::Identity()}};
  const Box box = Box::FromCorners(Eigen::Vector3d(2, 2, 2), Eigen::Vector3d(3, 3, 3));
  auto region = BuildRegion(parts, box);
  ASSERT_TRUE(region.ok()) << region.status();
  EXPECT_EQ(region->used_parts, std::vector<std::string>{"sparse"});
  EXPECT_EQ(region->tree->size(), 0u);
  EXPECT_EQ(region->tree->getRoot(), nullptr);
}

TEST(RegionBuilderTest, PlaceSubmapRejectsBadInputAndMovesTheTree) {
  const octomap::OcTree tree = SmallTree(0.1, Eigen::Vector3d(0.05, 0.05, 0.05), 1.0f);
  Transform sheared = Transform::Identity();
  sheared.matrix()(0, 1) = 0.5;
  EXPECT_EQ(PlaceSubmap(tree, sheared).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(PlaceSubmap(tree, Transform::Identity(), -1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto placed = PlaceSubmap(tree, MakeTransform(0, 0, Eigen::Vector3d(0.2, 0, 0)), 0.0);
  ASSERT_TRUE(placed.ok()) << placed.status();
  EXPECT_DOUBLE_EQ((*placed)->getResolution(), 0.1);
  EXPECT_EQ((*placed)->search(0.05, 0.05, 0.05), nullptr);
  const octomap::OcTreeNode* moved = (*placed)->search(0.25, 0.05, 0.05);
  ASSERT_NE(moved, nullptr);
  EXPECT_FLOAT_EQ(moved->getLogOdds(), 1.0f);
}

// A stop check counting how often the build asks it; it refuses from call `refuse_at` on.
struct CountingStop {
  std::atomic<int> calls{0};
  int refuse_at = std::numeric_limits<int>::max();
  absl::StatusCode code = absl::StatusCode::kCancelled;

  StopCheck Check() {
    return [this]() -> absl::Status {
      if (++calls < refuse_at) return absl::OkStatus();
      return absl::Status(code, "stopped by the test");
    };
  }
};

TEST_F(RegionGeb079Test, StopCheckIsAskedInsideOnePartAndStopsTheBuild) {
  // One part, turned so that every leaf is resampled (the long path).
  const std::vector<RegionPart> parts{
      {"map", map_.get(), MakeTransform(30, 0, Eigen::Vector3d(0.3, 0.1, 0))}};
  const Box box = TransformBox(parts[0].T_region_submap, bounds_);

  CountingStop never;
  RegionParams params;
  params.stop = never.Check();
  auto whole = BuildRegion(parts, box, params);
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_GT(whole->tree->size(), 0u);
  // Asked many times while the one part is moved, not only between parts.
  const int asked = never.calls.load();
  EXPECT_GT(asked, 20);

  for (const absl::StatusCode code :
       {absl::StatusCode::kCancelled, absl::StatusCode::kDeadlineExceeded}) {
    CountingStop halfway;
    halfway.refuse_at = asked / 2;
    halfway.code = code;
    params.stop = halfway.Check();
    auto stopped = BuildRegion(parts, box, params);
    ASSERT_FALSE(stopped.ok());
    EXPECT_EQ(stopped.status().code(), code);
    EXPECT_EQ(stopped.status().message(), "stopped by the test");
    // Once refused, the build asks no more than the workers' last questions.
    EXPECT_LE(halfway.calls.load(), asked / 2 + 2);
  }
}

TEST_F(RegionGeb079Test, StoppedTransformReturnsNullAndAnUnstoppedOneIsUnchanged) {
  const Transform T = MakeTransform(20, 0, Eigen::Vector3d::Zero());
  for (const TransformMethod method : {TransformMethod::kFast, TransformMethod::kExact}) {
    OctreeTransformParams params;
    params.method = method;
    params.resolution = 2 * res_;
    const auto plain = TransformOctree(*map_, T, params);
    int asked = 0;
    params.stop_requested = [&asked] { return ++asked < 0; };  // never true
    const auto polled = TransformOctree(*map_, T, params);
    ASSERT_NE(polled, nullptr);
    EXPECT_GT(asked, 0);
    EXPECT_EQ(polled->size(), plain->size());
    params.stop_requested = [] { return true; };
    EXPECT_EQ(TransformOctree(*map_, T, params), nullptr);
  }
}

}  // namespace
}  // namespace atlas::alignment
