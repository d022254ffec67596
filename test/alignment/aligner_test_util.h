// Real pairs for the facade's tests: a geb079 corridor pair moved by a known transform, and the
// thesis's own fr_079_t1 pair with its published ground truth (test/data/SOURCES.md).
#pragma once

#include <octomap/OcTree.h>

#include <memory>
#include <string>

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/frames.h"
#include "yaw_test_util.h"

namespace atlas::alignment::testing {

// The default parameters with a budget a loaded test machine cannot exhaust: where a test is not
// about the budget, a slow run must not turn into a refusal.
inline AlignerParams Unhurried() {
  AlignerParams params;
  params.time_budget_seconds = 600;
  return params;
}

inline const Aligner& UnhurriedAligner() {
  static const Aligner* aligner = new Aligner(Aligner::Create(Unhurried()).value());
  return *aligner;
}

// A scene and a model prepared once.
struct PreparedPair {
  PreparedMap scene, model;
};

inline std::unique_ptr<octomap::OcTree> ReadOt(const std::string& name) {
  std::unique_ptr<octomap::AbstractOcTree> tree(
      octomap::AbstractOcTree::read(std::string(ATLAS_TEST_DATA_DIR "/") + name));
  auto* oc = dynamic_cast<octomap::OcTree*>(tree.get());
  if (oc == nullptr) return nullptr;
  tree.release();
  return std::unique_ptr<octomap::OcTree>(oc);
}

// One geb079 pair: the scene is the western 18 m, the model the next 16 m (4 m shared), moved
// by a yaw of 150 degrees, a tilt and a shift. truth = T_scene_model.
struct GebPair {
  std::unique_ptr<octomap::OcTree> scene, model;
  Transform truth;
};

inline const GebPair& Pair() {
  static const GebPair* pair = [] {
    auto* p = new GebPair;
    const Transform T_model_map = MakePose(150.0, 3.0, -2.0, Eigen::Vector3d(5.0, -8.0, 0.3));
    p->scene = CropMove(Geb079(), GebSceneBox(), Transform::Identity());
    p->model = CropMove(Geb079(), GebModelBox(), T_model_map);
    p->truth = T_model_map.inverse();
    return p;
  }();
  return *pair;
}

// fr_079_t1: p_model = T p_map with R = Rx(5) Ry(5) Rz(60), t = (12, 6, 0.5); the scene is in
// the map frame, so T_scene_model = inverse(T).
inline Transform Fr079T1Truth() {
  const double d = M_PI / 180.0;
  Transform T = Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(5 * d, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(5 * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(60 * d, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(12, 6, 0.5);
  return T.inverse();
}

}  // namespace atlas::alignment::testing
