// Real fixtures for the default pipeline's tests: Freiburg building 079 (geb079.bt, 8 cm;
// fr_079.bt, 5 cm) and the Freiburg campus (fr_campus.bt, 20 cm, outdoor), cropped and moved by
// known transforms, as octrees (with the library's octree ops) or as clouds (for single stages).
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "atlas/alignment/octree_transform.h"
#include "map_cloud.h"

namespace atlas::alignment::testing {

inline std::unique_ptr<octomap::OcTree> LoadTree(const std::string& name) {
  return std::make_unique<octomap::OcTree>(std::string(ATLAS_TEST_DATA_DIR "/") + name);
}

inline const octomap::OcTree& Geb079() {
  static const std::unique_ptr<octomap::OcTree> tree = LoadTree("geb079.bt");
  return *tree;
}

inline const octomap::OcTree& Fr079() {
  static const std::unique_ptr<octomap::OcTree> tree = LoadTree("fr_079.bt");
  return *tree;
}

inline const octomap::OcTree& FrCampus() {
  static const std::unique_ptr<octomap::OcTree> tree = LoadTree("fr_campus.bt");
  return *tree;
}

// T = [Rz(yaw) Ry(pitch) Rx(roll) | xyz], degrees and metres.
inline Transform MakePose(double yaw_deg, double roll_deg, double pitch_deg,
                          const Eigen::Vector3d& xyz) {
  const double d = M_PI / 180.0;
  Transform T = Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

// The part of `tree` inside `box` (tree frame), moved by T_out_tree (identity: a plain crop).
inline std::unique_ptr<octomap::OcTree> CropMove(const octomap::OcTree& tree, const Box& box,
                                                 const Transform& T_out_tree) {
  OctreeTransformParams crop;
  crop.crop_dst = &box;
  std::unique_ptr<octomap::OcTree> cropped = TransformOctree(tree, Transform::Identity(), crop);
  if (T_out_tree.isApprox(Transform::Identity())) return cropped;
  OctreeTransformParams move;
  move.method = TransformMethod::kFast;  // kExact interpolates thin walls away
  return TransformOctree(*cropped, T_out_tree, move);
}

inline std::vector<Eigen::Vector3f> CropPoints(const std::vector<Eigen::Vector3f>& points,
                                               const Box& box) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : points) {
    if (box.Contains(p.cast<double>())) out.push_back(p);
  }
  return out;
}

// The points' coordinates in lexicographic order: equal for two orders of the same points.
inline std::vector<std::tuple<float, float, float>> SortedCoordinates(
    const std::vector<Eigen::Vector3f>& points) {
  std::vector<std::tuple<float, float, float>> out;
  for (const auto& p : points) out.emplace_back(p.x(), p.y(), p.z());
  std::sort(out.begin(), out.end());
  return out;
}

inline std::vector<Eigen::Vector3f> Move(const std::vector<Eigen::Vector3f>& points,
                                         const Transform& T) {
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  std::vector<Eigen::Vector3f> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(R * p + t);
  return out;
}

// geb079 boxes along its corridor: the scene's and the model's share x in [6, 10] m.
inline Box GebSceneBox() {
  return Box::FromCorners(Eigen::Vector3d(-8, -7.6, -0.5), Eigen::Vector3d(10, 7.5, 3.0));
}
inline Box GebModelBox() {
  return Box::FromCorners(Eigen::Vector3d(6, -7.6, -0.5), Eigen::Vector3d(22, 7.5, 3.0));
}

// fr_campus boxes east of the buildings, where the overlap (x in [140, 170] m) is mostly open
// ground and trees: the wall images do not find this pair, the ground's shape does.
inline Box CampusEastSceneBox() {
  return Box::FromCorners(Eigen::Vector3d(100, -100, -10), Eigen::Vector3d(170, -30, 40));
}
inline Box CampusEastModelBox() {
  return Box::FromCorners(Eigen::Vector3d(140, -100, -10), Eigen::Vector3d(223, -30, 40));
}
// p_model = T p_map for the model crop: a quarter turn and a shift.
inline Transform CampusEastModelFromMap() { return MakePose(270, 0, 0, Eigen::Vector3d(0, 20, 0)); }

}  // namespace atlas::alignment::testing
