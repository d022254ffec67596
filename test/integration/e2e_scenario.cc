#include "e2e_scenario.h"

#include "bench_octree_io.h"
#include "scenario.h"

namespace atlas::integration {

alignment::Box TidyupArea() {
  return alignment::Box::FromCorners(Eigen::Vector3d(-10.5, -8.4, -1.1),
                                     Eigen::Vector3d(2.4, 5.7, 2.4));
}

std::unique_ptr<TidyupScenario> TidyupScenario::Load(const std::string& data_dir, uint64_t seed) {
  auto map = bench::ReadOctreeFile(data_dir + "/fr_078_tidyup.bt");
  if (!map.ok()) return nullptr;
  return std::unique_ptr<TidyupScenario>(new TidyupScenario(std::move(*map), seed));
}

bench::TileLayout TidyupScenario::Layout(int columns, int rows) {
  bench::TileLayout layout;
  layout.area = TidyupArea();
  layout.columns = columns;
  layout.rows = rows;
  layout.overlap = 0.5;  // measured offline: at 40 % some neighbours did not align
  return layout;
}

std::vector<bench::SubmapCut> TidyupScenario::Tiles(int columns, int rows, uint64_t seed) const {
  return bench::CutSubmaps(*map_, bench::TileBoxes(Layout(columns, rows)), "tile-",
                           bench::RandomPoseParams(), seed);
}

std::vector<bench::SubmapCut> TidyupScenario::Six() const { return Tiles(kColumns, kRows, seed_); }

std::string TidyupScenario::RobotOf(size_t index) { return "robot-" + std::to_string(index / 2); }

alignment::Transform TidyupScenario::T_odom_map() const {
  return bench::TransformFromXyzRpy(Eigen::Vector3d(3.0, -2.0, 0.1),
                                    Eigen::Vector3d(0.5, -1.0, 40.0));
}

bench::SubmapCut TidyupScenario::NewVersionOfLast() const {
  const size_t last = kColumns * kRows - 1;
  alignment::Box grown = bench::TileBoxes(Layout(kColumns, kRows))[last];
  grown.min.x() -= 1.0;
  const alignment::Transform T_map_last =
      bench::RandomRigidPoses(last + 1, bench::RandomPoseParams(), seed_)[last];
  return bench::CutSubmap(*map_, grown, "tile-" + std::to_string(last), T_map_last);
}

bench::SubmapCut TidyupScenario::Further() const {
  const alignment::Box area = TidyupArea();
  const alignment::Box upper_middle = bench::TileBoxes(Layout(kColumns, kRows))[kColumns + 1];
  const alignment::Box box = alignment::Box::FromCorners(
      Eigen::Vector3d(upper_middle.min.x() + 1.5, upper_middle.min.y() + 1.0, area.min.z()),
      Eigen::Vector3d(upper_middle.max.x() + 2.5, area.max.y(), area.max.z()));
  bench::Rng rng(seed_ + 1);
  return bench::CutSubmap(*map_, box, "further",
                          bench::RandomRigidPose(bench::RandomPoseParams(), rng));
}

}  // namespace atlas::integration
