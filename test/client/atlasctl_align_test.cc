// atlasctl align --json on the thesis's own pair fr_079_t1 (test/data/SOURCES.md): the real
// binary, the real aligner, checked against the published ground truth.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "process_runner.h"

namespace atlas::client {
namespace {

using testing::Lines;
using testing::RunProcess;

// p_model = T p_map with T = [R | t], R = Rx(5) Ry(5) Rz(60), t = (12, 6, 0.5); the scene is in
// the map frame, so T_scene_model = T^-1.
Eigen::Matrix4d GroundTruthTSceneModel() {
  Eigen::Matrix4d t_model_map;
  t_model_map << 0.498097, -0.862730, 0.087156, 12.0,  //
      0.866528, 0.491519, -0.086824, 6.0,              //
      0.032067, 0.118770, 0.992404, 0.5,               //
      0, 0, 0, 1;
  return t_model_map.inverse();
}

TEST(AtlasctlAlign, Fr079T1MatchesTheGroundTruth) {
  const std::string dir = std::string(ATLAS_TEST_DATA_DIR) + "/fr_079_t1/";
  const auto r = RunProcess({ATLASCTL_PATH, "align", dir + "scene.ot", dir + "model.ot", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // exactly one JSON object
  ASSERT_TRUE(j.is_object());
  for (const char* key :
       {"success", "T_scene_model", "scores", "stages", "reason", "method", "total_seconds",
        "reason_code", "information", "overlap", "verification_score", "runner_up_score"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j.at("reason_code"), "none");
  ASSERT_EQ(j.at("information").size(), 36u);
  EXPECT_GT(j.at("information").at(35).get<double>(), 0.0);  // t_z x t_z
  EXPECT_GT(j.at("overlap").get<double>(), 0.0);
  EXPECT_GT(j.at("verification_score").get<double>(), 0.0);
  EXPECT_TRUE(j.at("scores").is_object());
  EXPECT_TRUE(j.at("stages").is_object());
  ASSERT_EQ(j.at("T_scene_model").size(), 16u);
  ASSERT_TRUE(j.at("success").get<bool>()) << "reason: " << j.at("reason");
  EXPECT_EQ(j.at("reason"), "");

  Eigen::Matrix4d estimate;
  for (int i = 0; i < 16; ++i) estimate(i / 4, i % 4) = j.at("T_scene_model").at(i).get<double>();
  const Eigen::Matrix4d truth = GroundTruthTSceneModel();
  const Eigen::Matrix3d r_err =
      estimate.topLeftCorner<3, 3>() * truth.topLeftCorner<3, 3>().transpose();
  const double rot_err_deg =
      std::acos(std::clamp((r_err.trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
  const double trans_err = (estimate.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm();
  RecordProperty("rotation_error_deg", std::to_string(rot_err_deg));
  RecordProperty("translation_error_m", std::to_string(trans_err));
  EXPECT_LE(rot_err_deg, 1.0);
  EXPECT_LE(trans_err, 0.1);
}

TEST(AtlasctlAlign, MissingFileIsExitOneWithOneLine) {
  const auto r = RunProcess({ATLASCTL_PATH, "align", "/nonexistent/scene.ot",
                             std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt", "--json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  ASSERT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("atlasctl: align: NOT_FOUND", 0), 0u) << r.err;
}

TEST(AtlasctlAlign, UnknownMethodIsAUsageError) {
  const std::string geb = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
  const auto r = RunProcess({ATLASCTL_PATH, "align", geb, geb, "--method", "no-such-method"});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("no-such-method"), std::string::npos);
}

TEST(AtlasctlAlign, BadParamsFileIsAUsageError) {
  const std::string dir = testing::MakeTempDir("atlasctl_params_");
  testing::WriteWholeFile(dir + "/p.json", R"({"no_such_parameter": 1})");
  const std::string geb = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
  const auto r = RunProcess({ATLASCTL_PATH, "align", geb, geb, "--params", dir + "/p.json"});
  testing::RemoveTree(dir);
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("no_such_parameter"), std::string::npos) << r.err;
}

// Offline merge: geb079 fused with itself moved 2 m along x; the result's known space must grow
// by those 2 m at the +x end and keep the scene's resolution.
TEST(AtlasctlMerge, FusesTheMovedModelIntoTheScene) {
  const std::string geb = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
  const std::string dir = testing::MakeTempDir("atlasctl_merge_");
  const std::string out = dir + "/merged.bt";
  const auto r = RunProcess({ATLASCTL_PATH, "merge", geb, geb, "--transform",
                             "1 0 0 2  0 1 0 0  0 0 1 0  0 0 0 1", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  octomap::OcTree scene(0.1), merged(0.1);
  {
    std::ifstream in(geb, std::ios::binary);
    ASSERT_TRUE(scene.readBinary(in));
  }
  {
    std::ifstream in(out, std::ios::binary);
    ASSERT_TRUE(merged.readBinary(in));
  }
  testing::RemoveTree(dir);
  EXPECT_DOUBLE_EQ(merged.getResolution(), scene.getResolution());
  double sx0, sy0, sz0, sx1, sy1, sz1, mx0, my0, mz0, mx1, my1, mz1;
  scene.getMetricMin(sx0, sy0, sz0);
  scene.getMetricMax(sx1, sy1, sz1);
  merged.getMetricMin(mx0, my0, mz0);
  merged.getMetricMax(mx1, my1, mz1);
  EXPECT_NEAR(mx0, sx0, 0.2);
  EXPECT_NEAR(mx1, sx1 + 2.0, 0.2);
  EXPECT_NEAR(my0, sy0, 0.2);
  EXPECT_NEAR(my1, sy1, 0.2);
}

TEST(AtlasctlMerge, NonRigidTransformIsAUsageError) {
  const std::string geb = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
  const auto r = RunProcess({ATLASCTL_PATH, "merge", geb, geb, "--transform",
                             "2 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1", "-o", "/nonexistent/x.bt"});
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(Lines(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("atlasctl: merge: --transform: not a rigid transform", 0), 0u) << r.err;
}

}  // namespace
}  // namespace atlas::client
