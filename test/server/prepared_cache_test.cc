#include "atlas/server/prepared_cache.h"

#include <gtest/gtest.h>

#include "atlas/alignment/box.h"
#include "atlas/alignment/octree_transform.h"

namespace atlas::server {
namespace {

// A real piece of geb079 (8 cm), decoded once.
OctreeCache::TreePtr Piece() {
  static const OctreeCache::TreePtr piece = [] {
    const octomap::OcTree geb(std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt");
    const alignment::Box box =
        alignment::Box::FromCorners(Eigen::Vector3d(-8, -7.6, -0.5), Eigen::Vector3d(4, 7.5, 3.0));
    alignment::OctreeTransformParams crop;
    crop.crop_dst = &box;
    return OctreeCache::TreePtr(
        alignment::TransformOctree(geb, alignment::Transform::Identity(), crop));
  }();
  return piece;
}

storage::SubmapRecord Record(const std::string& id, uint32_t version) {
  storage::SubmapRecord record;
  record.submap_id = id;
  record.version = version;
  return record;
}

TEST(PreparedCacheTest, PreparesEachVersionOnceAndKeepsItsSignature) {
  auto aligner = alignment::Aligner::Create(alignment::AlignerParams{});
  ASSERT_TRUE(aligner.ok()) << aligner.status();
  PreparedCache cache(PreparedCache::Params{1ull << 30});
  int loads = 0;
  const PreparedCache::TreeLoader load = [&]() -> absl::StatusOr<OctreeCache::TreePtr> {
    ++loads;
    return Piece();
  };
  EXPECT_FALSE(cache.Signature("a", 1, "default").has_value());
  auto first = cache.GetOrPrepare(Record("a", 1), *aligner, load, {});
  ASSERT_TRUE(first.ok()) << first.status();
  auto again = cache.GetOrPrepare(Record("a", 1), *aligner, load, {});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(loads, 1);
  EXPECT_EQ(cache.entries(), 1u);
  EXPECT_EQ(cache.bytes(), first->SizeBytes());
  EXPECT_GT(cache.bytes(), 0u);
  ASSERT_TRUE(cache.Signature("a", 1, "default").has_value());
  EXPECT_FALSE(cache.Signature("a", 1, "thesis-sacia-icp").has_value());  // keyed by method

  // A new version is a new key; only the newest version's signature is kept.
  ASSERT_TRUE(cache.GetOrPrepare(Record("a", 2), *aligner, load, {}).ok());
  EXPECT_EQ(loads, 2);
  EXPECT_FALSE(cache.Signature("a", 1, "default").has_value());
  EXPECT_TRUE(cache.Signature("a", 2, "default").has_value());

  cache.Erase("a");
  EXPECT_EQ(cache.entries(), 0u);
  EXPECT_EQ(cache.bytes(), 0u);
  EXPECT_FALSE(cache.Signature("a", 2, "default").has_value());
}

TEST(PreparedCacheTest, ALoadErrorIsPassedOnAndNothingIsKept) {
  auto aligner = alignment::Aligner::Create(alignment::AlignerParams{});
  ASSERT_TRUE(aligner.ok()) << aligner.status();
  PreparedCache cache(PreparedCache::Params{1ull << 30});
  auto failed = cache.GetOrPrepare(
      Record("x", 1), *aligner,
      []() -> absl::StatusOr<OctreeCache::TreePtr> { return absl::DataLossError("broken blob"); },
      {});
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(cache.entries(), 0u);
}

TEST(PreparedCacheTest, ZeroCapacityPreparesEveryTime) {
  auto aligner = alignment::Aligner::Create(alignment::AlignerParams{});
  ASSERT_TRUE(aligner.ok()) << aligner.status();
  PreparedCache cache(PreparedCache::Params{0});
  int loads = 0;
  const PreparedCache::TreeLoader load = [&]() -> absl::StatusOr<OctreeCache::TreePtr> {
    ++loads;
    return Piece();
  };
  ASSERT_TRUE(cache.GetOrPrepare(Record("a", 1), *aligner, load, {}).ok());
  ASSERT_TRUE(cache.GetOrPrepare(Record("a", 1), *aligner, load, {}).ok());
  EXPECT_EQ(loads, 2);
  EXPECT_EQ(cache.entries(), 0u);
}

}  // namespace
}  // namespace atlas::server
