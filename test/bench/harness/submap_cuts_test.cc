// The end-to-end submap cuts and map comparisons on a real map (geb079, 8 cm): tiles cover the
// area with the overlap asked for, each cut moved back by its truth lands on the original's
// occupied voxels (and a truth off by 0.4 m on x and y does not), poses are reproducible from the
// seed, and the comparison scores the original against itself and against a shifted copy.
#include "submap_cuts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "atlas/alignment/octree_transform.h"
#include "bench_octree_io.h"
#include "map_agreement.h"

namespace atlas::bench {
namespace {

class SubmapCutsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto map = ReadOctreeFile(std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt");
    ASSERT_TRUE(map.ok()) << map.status();
    map_ = std::move(*map);
  }
  std::unique_ptr<octomap::OcTree> map_;
  const alignment::Box area_ =
      alignment::Box::FromCorners(Eigen::Vector3d(-8, -8, -0.4), Eigen::Vector3d(8, 4, 2.9));
};

TEST_F(SubmapCutsTest, TilesCoverTheAreaWithTheOverlapAsked) {
  TileLayout layout;
  layout.area = area_;
  layout.columns = 3;
  layout.rows = 2;
  layout.overlap = 0.5;
  const std::vector<alignment::Box> boxes = TileBoxes(layout);
  ASSERT_EQ(boxes.size(), 6u);
  EXPECT_DOUBLE_EQ(boxes.front().min.x(), area_.min.x());
  EXPECT_DOUBLE_EQ(boxes.front().min.y(), area_.min.y());
  EXPECT_NEAR(boxes.back().max.x(), area_.max.x(), 1e-9);
  EXPECT_NEAR(boxes.back().max.y(), area_.max.y(), 1e-9);
  const double width = boxes[0].Size().x();
  EXPECT_NEAR(boxes[1].min.x(), boxes[0].min.x() + 0.5 * width, 1e-9);  // half shared along x
  EXPECT_NEAR(boxes[3].min.y(), boxes[0].min.y() + 0.5 * boxes[0].Size().y(), 1e-9);
  for (const alignment::Box& box : boxes) {
    EXPECT_DOUBLE_EQ(box.min.z(), area_.min.z());
    EXPECT_DOUBLE_EQ(box.max.z(), area_.max.z());
  }
}

TEST_F(SubmapCutsTest, CutsMovedBackByTheirTruthLandOnTheOriginal) {
  TileLayout layout;
  layout.area = area_;
  layout.columns = 2;
  layout.rows = 1;
  const std::vector<SubmapCut> cuts =
      CutSubmaps(*map_, TileBoxes(layout), "t", RandomPoseParams(), 7);
  ASSERT_EQ(cuts.size(), 2u);
  EXPECT_EQ(cuts[0].id, "t0");
  EXPECT_EQ(cuts[1].id, "t1");
  for (const SubmapCut& cut : cuts) {
    EXPECT_GT(cut.occupied_voxels, 5000u) << cut.id;
    // The frame really moved: its data is not where the map had it.
    EXPECT_GT(alignment::TranslationError(cut.T_map_submap, alignment::Transform::Identity()) +
                  alignment::RotationErrorDeg(cut.T_map_submap, alignment::Transform::Identity()),
              1.0);
    const alignment::Box crop = cut.crop_map;
    const auto in_crop = [&](const Eigen::Vector3d& p) {
      return (p.array() > crop.min.array() + 0.2).all() &&
             (p.array() < crop.max.array() - 0.2).all();
    };
    const auto placed = alignment::TransformOctree(*cut.tree, cut.T_map_submap);
    const MapAgreement right =
        CompareMaps(*map_, *placed, alignment::Transform::Identity(), in_crop);
    EXPECT_GT(right.Recall(), 0.97) << cut.id;
    EXPECT_LT(right.OnFreeShare(), 0.01) << cut.id;
    alignment::Transform off = cut.T_map_submap;
    off.translation() += Eigen::Vector3d(0.4, 0.4, 0.0);  // walls along x and y both miss
    const auto misplaced = alignment::TransformOctree(*cut.tree, off);
    const MapAgreement wrong =
        CompareMaps(*map_, *misplaced, alignment::Transform::Identity(), in_crop);
    EXPECT_LT(wrong.Recall(), 0.6) << cut.id;
    EXPECT_GT(wrong.OnFreeShare(), 0.05) << cut.id;
    // The centroid is where the data is.
    const Eigen::Vector3d centroid_map = cut.T_map_submap * cut.centroid_submap;
    EXPECT_TRUE(crop.Contains(centroid_map)) << cut.id;
  }
  // The same seed gives the same poses.
  const std::vector<SubmapCut> again =
      CutSubmaps(*map_, TileBoxes(layout), "t", RandomPoseParams(), 7);
  EXPECT_TRUE(again[1].T_map_submap.isApprox(cuts[1].T_map_submap, 1e-12));
}

TEST(PlacementErrorTest, MeasuresWhereThePointIs) {
  alignment::Transform truth = alignment::Transform::Identity();
  alignment::Transform estimate = alignment::Transform::Identity();
  estimate.rotate(Eigen::AngleAxisd(M_PI / 180.0, Eigen::Vector3d::UnitZ()));  // 1 deg about z
  const PlacementError at_origin = PlacementErrorAt(estimate, truth, Eigen::Vector3d::Zero());
  EXPECT_NEAR(at_origin.rotation_deg, 1.0, 1e-9);
  EXPECT_NEAR(at_origin.translation_m, 0.0, 1e-12);
  const PlacementError far = PlacementErrorAt(estimate, truth, Eigen::Vector3d(10, 0, 0));
  EXPECT_NEAR(far.translation_m, 10 * 2 * std::sin(M_PI / 360.0), 1e-9);
}

}  // namespace
}  // namespace atlas::bench
