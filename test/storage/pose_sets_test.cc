// The optimised pose sets: stored whole, numbered, the newest read back bit for bit, older
// ones dropped, bad values refused without touching what is stored.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using ::testing::HasSubstr;
using testing_util::AtlasDbTest;

class PoseSetsTest : public AtlasDbTest {};
STORAGE_INSTANTIATE_ALL_BACKENDS(PoseSetsTest);

PoseSet TwoPoses(double x) {
  PoseSet set;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 3) = x;
  set.poses.push_back({"a", 1, "a", Eigen::Matrix4d::Identity()});
  set.poses.push_back({"b", 2, "a", T});
  set.suspects.push_back({7, 3.5, -0.0});
  return set;
}

TEST_P(PoseSetsTest, TheNewestSetComesBackWholeAndOlderOnesAreDropped) {
  ASSERT_OK_AND_ASSIGN(const PoseSet none, db().NewestPoseSet());
  EXPECT_EQ(none.pose_version, 0);
  EXPECT_TRUE(none.poses.empty());

  ASSERT_OK_AND_ASSIGN(const int64_t first, db().StorePoseSet(TwoPoses(1.0)));
  ASSERT_OK_AND_ASSIGN(const int64_t second, db().StorePoseSet(TwoPoses(0.1)));
  EXPECT_EQ(first, 1);
  EXPECT_EQ(second, 2);
  ASSERT_OK_AND_ASSIGN(const PoseSet newest, db().NewestPoseSet());
  EXPECT_EQ(newest.pose_version, 2);
  EXPECT_GT(newest.created_unix_ms, 0);
  ASSERT_EQ(newest.poses.size(), 2u);
  EXPECT_EQ(newest.poses[1].submap_id, "b");
  EXPECT_EQ(newest.poses[1].submap_version, 2u);
  EXPECT_EQ(newest.poses[1].component_id, "a");
  EXPECT_EQ(newest.poses[1].T_component_submap(0, 3), 0.1);  // bit-exact
  ASSERT_EQ(newest.suspects.size(), 1u);
  EXPECT_EQ(newest.suspects[0].edge_id, 7);
  EXPECT_EQ(newest.suspects[0].rotation_deg, 3.5);
  EXPECT_TRUE(std::signbit(newest.suspects[0].translation_m));  // -0.0 kept
}

TEST_P(PoseSetsTest, BadValuesAreRefusedAndTheStoredSetStays) {
  ASSERT_TRUE(db().StorePoseSet(TwoPoses(1.0)).ok());
  PoseSet nan = TwoPoses(std::numeric_limits<double>::quiet_NaN());
  PoseSet no_version = TwoPoses(1.0);
  no_version.poses[0].submap_version = 0;
  PoseSet bad_suspect = TwoPoses(1.0);
  bad_suspect.suspects[0].rotation_deg = std::numeric_limits<double>::infinity();
  for (const auto& [set, why] : {std::pair{nan, "non-finite pose"},
                                 {no_version, "version 0"},
                                 {bad_suspect, "non-finite residual"}}) {
    const auto stored = db().StorePoseSet(set);
    EXPECT_TRUE(absl::IsInvalidArgument(stored.status())) << why;
    EXPECT_THAT(std::string(stored.status().message()), HasSubstr(why));
  }
  ASSERT_OK_AND_ASSIGN(const PoseSet newest, db().NewestPoseSet());
  EXPECT_EQ(newest.pose_version, 1);
  EXPECT_EQ(newest.poses.size(), 2u);
}

}  // namespace
}  // namespace atlas::storage
