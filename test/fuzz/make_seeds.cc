// Writes the seed corpus of every fuzz target from real inputs: crops of the test/data maps in
// both file formats (and a ColorOcTree), upload headers with each kind of pose hint, region
// queries over the fuzzed atlas, and the example config. Also creates the empty corpus folders
// the fuzzers grow.
//
// Usage: atlas_fuzz_seeds DATA_DIR EXAMPLE_CONFIG SEED_DIR CORPUS_DIR
#include <octomap/ColorOcTree.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "atlas/v1/atlas.pb.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;
using atlas::alignment::OctreeFormat;

const char* const kTargets[] = {"octree_decode", "upload_header", "region_query", "config"};

void Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) {
    std::fprintf(stderr, "atlas_fuzz_seeds: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

std::string ColorTreeBytes(const octomap::OcTree& tree) {
  octomap::ColorOcTree color(tree.getResolution());
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    auto* node = color.updateNode(it.getKey(), it->getLogOdds());
    node->setColor(200, 30, static_cast<uint8_t>(it.getDepth() * 10));
  }
  std::ostringstream out;
  color.write(out);
  return out.str();
}

void WriteOctreeSeeds(const fs::path& data_dir, const fs::path& dir) {
  // The smaller maps only: the seeds are written by an instrumented build on every test run.
  const std::vector<std::pair<std::string, double>> crops = {
      {"geb079.bt", 0.3}, {"fr_079.bt", 0.25}, {"fr_078_tidyup.bt", 0.2}};
  int index = 0;
  for (const auto& [map, half_size] : crops) {
    const auto tree = atlas::fuzz::LoadMapOrDie((data_dir / map).string());
    const auto crop = atlas::fuzz::CropAroundOccupied(*tree, half_size);
    const std::string name = "crop" + std::to_string(index++);
    Write(dir / (name + ".bt"), atlas::alignment::EncodeOctree(*crop, OctreeFormat::kBinary));
    Write(dir / (name + ".ot"), atlas::alignment::EncodeOctree(*crop, OctreeFormat::kFull));
    if (index == 1) Write(dir / "color.ot", ColorTreeBytes(*crop));
  }
  const octomap::OcTree empty(0.1);
  Write(dir / "empty.bt", atlas::alignment::EncodeOctree(empty, OctreeFormat::kBinary));
}

void SetMatrix(const Eigen::Matrix4d& m, atlas::v1::Matrix4* out) {
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) out->add_m(m(row, col));
  }
}

void WriteHeaderSeeds(const fs::path& dir) {
  const Eigen::Matrix4d T =
      (Eigen::Translation3d(1.0, 2.0, 0.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()))
          .matrix();
  for (int kind = 0; kind < 3; ++kind) {
    atlas::v1::UploadSubmapRequest message;
    atlas::v1::UploadHeader* header = message.mutable_header();
    header->set_robot_id("r" + std::to_string(kind));
    header->set_submap_id("s" + std::to_string(kind));
    header->set_format(kind == 1 ? atlas::v1::OCTREE_FORMAT_OT : atlas::v1::OCTREE_FORMAT_BT);
    if (kind == 0) header->mutable_pose()->mutable_unknown();
    if (kind == 1) {
      header->mutable_pose()->mutable_relative()->set_reference_submap_id("ref");
      SetMatrix(T, header->mutable_pose()->mutable_relative()->mutable_t_reference_submap());
    }
    if (kind == 2)
      SetMatrix(T, header->mutable_pose()->mutable_odometry()->mutable_t_odom_submap());
    Write(dir / ("header" + std::to_string(kind)), message.SerializeAsString());
  }
}

void WriteRegionSeeds(const fs::path& dir) {
  const double resolutions[] = {0.0, 0.1, 0.05};
  const char* const references[] = {"", "a", "b"};
  for (int i = 0; i < 3; ++i) {
    atlas::v1::QueryRegionRequest request;
    auto* box = request.mutable_box();
    box->mutable_min()->set_x(-1.0 - i);
    box->mutable_min()->set_y(-1.0);
    box->mutable_min()->set_z(-0.5);
    box->mutable_max()->set_x(1.0);
    box->mutable_max()->set_y(1.0 + i);
    box->mutable_max()->set_z(2.0);
    request.set_resolution(resolutions[i]);
    request.set_reference_submap_id(references[i]);
    request.set_format(i == 1 ? atlas::v1::OCTREE_FORMAT_OT : atlas::v1::OCTREE_FORMAT_BT);
    Write(dir / ("query" + std::to_string(i)), request.SerializeAsString());
  }
}

void WriteConfigSeeds(const fs::path& example, const fs::path& dir) {
  Write(dir / "example.yaml", atlas::fuzz::ReadFileOrDie(example.string()));
  Write(dir / "small.yaml", "listen: \"[::1]:0\"\nworkers: 2\nlog_level: warn\n");
  Write(dir / "flow.yaml", "{db: /tmp/a.db, queue_capacity: 8, shutdown_grace_seconds: 0.5}\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: atlas_fuzz_seeds DATA_DIR EXAMPLE_CONFIG SEED_DIR CORPUS_DIR\n");
    return 2;
  }
  const fs::path seeds = argv[3];
  for (const char* target : kTargets) {
    fs::create_directories(seeds / target);
    fs::create_directories(fs::path(argv[4]) / target);
  }
  WriteOctreeSeeds(argv[1], seeds / "octree_decode");
  WriteHeaderSeeds(seeds / "upload_header");
  WriteRegionSeeds(seeds / "region_query");
  WriteConfigSeeds(argv[2], seeds / "config");
  return 0;
}
