#include "fuzz_support.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "atlas/alignment/region_builder.h"

namespace atlas::fuzz {
namespace {

[[noreturn]] void Die(const std::string& message) {
  std::fprintf(stderr, "fuzz set-up: %s\n", message.c_str());
  std::abort();
}

}  // namespace

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Die("cannot read " + path);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

std::unique_ptr<octomap::OcTree> LoadMapOrDie(const std::string& path) {
  const auto format = alignment::FormatFromPath(path);
  if (!format) Die(path + " is neither .bt nor .ot");
  auto tree = alignment::DecodeOctree(ReadFileOrDie(path), *format);
  if (!tree.ok()) Die(path + ": " + std::string(tree.status().message()));
  return std::move(*tree);
}

std::unique_ptr<octomap::OcTree> CropAroundOccupied(const octomap::OcTree& tree, double half_size) {
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const Eigen::Vector3d centre(it.getX(), it.getY(), it.getZ());
    const alignment::Box box = alignment::Box::FromCorners((centre.array() - half_size).matrix(),
                                                           (centre.array() + half_size).matrix());
    std::vector<alignment::RegionPart> parts(1);
    parts[0].name = "map";
    parts[0].tree = &tree;
    auto region = alignment::BuildRegion(parts, box);
    if (!region.ok()) Die(std::string(region.status().message()));
    return std::move(region->tree);
  }
  Die("the map has no occupied leaf");
}

std::string CropBytes(const std::string& map_path, double half_size,
                      alignment::OctreeFormat format) {
  return alignment::EncodeOctree(*CropAroundOccupied(*LoadMapOrDie(map_path), half_size), format);
}

}  // namespace atlas::fuzz
