// End to end: starts a real atlasd on 127.0.0.1:0 with a temporary database, then drives it with
// the real atlasctl binary through the walk-through: upload, list, jobs --wait, region, graph,
// get, delete, and the error cases scripts rely on.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "atlasctl_fixture.h"

namespace atlas::client {
namespace {

using testing::Lines;
using testing::ProcessResult;
using testing::ReadWholeFile;

const std::string kDataDir = ATLAS_TEST_DATA_DIR;
const std::string kPngMagic("\x89PNG\r\n\x1a\n", 8);
// geb079's coordinates -> the reference's frame: 2 m along x.
constexpr const char* kShift = "1 0 0 2  0 1 0 0  0 0 1 0  0 0 0 1";

TEST_F(AtlasctlTest, WalkThrough) {
  const ProcessResult status = Ctl({"status"});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("submaps:"), std::string::npos) << status.out;

  // Two robots, unknown relative pose; then a third submap with a known pose.
  ProcessResult up = Ctl({"upload", "--robot", "r1", "--id", "geb079", kDataDir + "/geb079.bt"});
  ASSERT_EQ(up.exit_code, 0) << up.err;
  ASSERT_EQ(Lines(up.out).size(), 1u);
  EXPECT_EQ(up.out.find_first_not_of("0123456789\n"), std::string::npos) << up.out;  // job id
  up = Ctl({"upload", "--robot", "r2", "--id", "tidyup", kDataDir + "/fr_078_tidyup.bt"});
  ASSERT_EQ(up.exit_code, 0) << up.err;
  up = Ctl({"upload", "--robot", "r1", "--id", "geb079_b", "--relative-to", "geb079", "--transform",
            kShift, kDataDir + "/geb079.bt"});
  ASSERT_EQ(up.exit_code, 0) << up.err;

  nlohmann::json list = ListJson();
  ASSERT_EQ(list.at("submaps").size(), 3u);
  nlohmann::json geb;
  std::set<std::string> ids;
  for (const auto& s : list.at("submaps")) {
    ids.insert(s.at("id").get<std::string>());
    if (s.at("id") == "geb079") geb = s;
  }
  EXPECT_EQ(ids, (std::set<std::string>{"geb079", "tidyup", "geb079_b"}));
  ASSERT_TRUE(geb.is_object());
  EXPECT_EQ(geb.at("robot"), "r1");
  EXPECT_NEAR(geb.at("resolution").get<double>(), 0.08, 1e-6);
  EXPECT_GT(geb.at("nodes").get<uint64_t>(), 0u);
  const ProcessResult by_robot = Ctl({"list", "--json", "--robot", "r2"});
  ASSERT_EQ(by_robot.exit_code, 0) << by_robot.err;
  EXPECT_EQ(nlohmann::json::parse(by_robot.out).at("submaps").size(), 1u);
  const ProcessResult table = Ctl({"list"});
  ASSERT_EQ(table.exit_code, 0);
  EXPECT_EQ(Lines(table.out).size(), 4u) << table.out;  // header + 3 rows

  const ProcessResult wait = Ctl({"jobs", "--wait", "--json", "--timeout", "600"}, 700);
  ASSERT_EQ(wait.exit_code, 0) << wait.err;
  // Parsed into a local first: a range-for over a member of a temporary reads freed memory.
  const nlohmann::json waited = nlohmann::json::parse(wait.out);
  for (const auto& job : waited.at("jobs")) {
    EXPECT_NE(job.at("state"), "queued");
    EXPECT_NE(job.at("state"), "running");
  }

  // Nothing is active any more: --watch says so and returns at once.
  const ProcessResult watch = Ctl({"jobs", "--watch", "--timeout", "60"}, 120);
  ASSERT_EQ(watch.exit_code, 0) << watch.err;
  EXPECT_EQ(watch.out, "no active jobs\n");

  // A box around the middle of geb079 (its own frame), merged with geb079_b by the known pose.
  const auto& bmin = geb.at("bbox").at("min");
  const auto& bmax = geb.at("bbox").at("max");
  const double cx = (bmin.at(0).get<double>() + bmax.at(0).get<double>()) / 2;
  const double cy = (bmin.at(1).get<double>() + bmax.at(1).get<double>()) / 2;
  std::ostringstream min_arg, max_arg;
  min_arg << cx - 3 << "," << cy - 3 << "," << bmin.at(2).get<double>();
  max_arg << cx + 3 << "," << cy + 3 << "," << bmax.at(2).get<double>();
  const std::string out_bt = dir_ + "/region.bt";
  const std::string top_png = dir_ + "/top.png";
  const ProcessResult region = Ctl({"region", "--min", min_arg.str(), "--max", max_arg.str(),
                                    "--ref", "geb079", "-o", out_bt, "--png", top_png});
  ASSERT_EQ(region.exit_code, 0) << region.err;
  EXPECT_NE(region.out.find("geb079_b"), std::string::npos) << region.out;
  {
    octomap::OcTree tree(0.1);
    std::ifstream in(out_bt, std::ios::binary);
    ASSERT_TRUE(tree.readBinary(in));
    EXPECT_NEAR(tree.getResolution(), 0.08, 1e-6);
    EXPECT_GT(tree.getNumLeafNodes(), 100u);
    double x0, y0, z0, x1, y1, z1;
    tree.getMetricMin(x0, y0, z0);
    tree.getMetricMax(x1, y1, z1);
    EXPECT_GE(x0, cx - 3 - 0.5);
    EXPECT_LE(x1, cx + 3 + 0.5);
  }
  EXPECT_EQ(ReadWholeFile(top_png).substr(0, 8), kPngMagic);

  // Graph: JSON shape, the known-pose edge in its documented frames, SVG and PNG renders.
  const ProcessResult graph = Ctl({"graph", "--format", "json"});
  ASSERT_EQ(graph.exit_code, 0) << graph.err;
  const nlohmann::json g = nlohmann::json::parse(graph.out);
  ASSERT_EQ(g.at("nodes").size(), 3u);
  for (const auto& n : g.at("nodes")) {
    EXPECT_EQ(n.at("pose").size(), 16u);
    EXPECT_TRUE(n.contains("robot"));
    EXPECT_TRUE(n.contains("component"));
  }
  EXPECT_FALSE(g.at("components").empty());
  bool found_relative = false;
  for (const auto& e : g.at("edges")) {
    EXPECT_EQ(e.at("transform").size(), 16u);
    EXPECT_TRUE(e.at("scores").is_object());
    const std::set<std::string> ends = {e.at("from").get<std::string>(),
                                        e.at("to").get<std::string>()};
    // The robot's given edge keeps its transform whatever its refinement made of it.
    if (ends == std::set<std::string>{"geb079", "geb079_b"} && e.at("method") == "relative") {
      found_relative = true;
      // T_from_to maps to's coordinates into from's frame.
      Eigen::Matrix4d expected = Eigen::Matrix4d::Identity();
      expected(0, 3) = 2.0;
      if (e.at("from") == "geb079_b") expected = expected.inverse().eval();
      EXPECT_LT((MatrixOf(e.at("transform")) - expected).norm(), 1e-6) << e.dump();
    }
  }
  EXPECT_TRUE(found_relative) << g.at("edges").dump();
  std::string component_geb, component_geb_b;
  for (const auto& n : g.at("nodes")) {
    if (n.at("id") == "geb079") component_geb = n.at("component");
    if (n.at("id") == "geb079_b") component_geb_b = n.at("component");
  }
  EXPECT_EQ(component_geb, component_geb_b);

  const ProcessResult svg = Ctl({"graph", "--format", "svg"});
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_NE(svg.out.find("<svg"), std::string::npos);
  const std::string graph_png = dir_ + "/graph.png";
  const ProcessResult png = Ctl({"graph", "--format", "png", "-o", graph_png});
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(ReadWholeFile(graph_png).substr(0, 8), kPngMagic);
  const ProcessResult dot = Ctl({"graph", "--format", "dot"});
  ASSERT_EQ(dot.exit_code, 0) << dot.err;
  EXPECT_NE(dot.out.find("graph"), std::string::npos);

  // get returns the uploaded bytes unchanged.
  const std::string copy = dir_ + "/copy.bt";
  const ProcessResult get = Ctl({"get", "geb079", "-o", copy});
  ASSERT_EQ(get.exit_code, 0) << get.err;
  EXPECT_TRUE(ReadWholeFile(copy) == ReadWholeFile(kDataDir + "/geb079.bt"));

  const ProcessResult del = Ctl({"delete", "tidyup"});
  ASSERT_EQ(del.exit_code, 0) << del.err;
  list = ListJson();
  EXPECT_EQ(list.at("submaps").size(), 2u);
  for (const auto& s : list.at("submaps")) EXPECT_NE(s.at("id"), "tidyup");

  const ProcessResult jobs = Ctl({"jobs", "--json"});
  ASSERT_EQ(jobs.exit_code, 0) << jobs.err;
  EXPECT_TRUE(nlohmann::json::parse(jobs.out).at("jobs").is_array());
}

TEST_F(AtlasctlTest, ErrorsAreOneLineWithTheDocumentedExitCodes) {
  ExpectOneErrorLine(Ctl({"get", "no-such-submap", "-o", dir_ + "/x.bt"}), 1,
                     "atlasctl: get: NOT_FOUND");
  ExpectOneErrorLine(Ctl({"delete", "no-such-submap"}), 1, "atlasctl: delete: NOT_FOUND");
  ExpectOneErrorLine(Ctl({"upload", "--robot", "r1", "--id", "x", "--relative-to", "no-such-ref",
                          "--transform", kShift, kDataDir + "/geb079.bt"}),
                     1, "atlasctl: upload: ");
  // Usage errors: caught before any call.
  ExpectOneErrorLine(Ctl({"upload", "--robot", "r1", "--id", "x", "--relative-to", "geb079",
                          "--transform", "1 0 0", kDataDir + "/geb079.bt"}),
                     2, "atlasctl: upload: --transform: expected 16 numbers");
  ExpectOneErrorLine(Ctl({"upload", "--robot", "r1", "--id", "x", "--odom",
                          "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 nan", kDataDir + "/geb079.bt"}),
                     2, "atlasctl: upload: --odom:");
  ExpectOneErrorLine(Ctl({"region", "--min", "1,2", "--max", "3,4,5", "-o", dir_ + "/r.bt"}), 2,
                     "atlasctl: region: --min:");
  ExpectOneErrorLine(Ctl({"region", "--min", "0,0,0", "--max", "1,1,1", "-o", dir_ + "/r.xyz"}), 2,
                     "atlasctl: region: ");
  ExpectOneErrorLine(Ctl({"graph", "--format", "gif"}), 2, "atlasctl: graph: ");
  ExpectOneErrorLine(Ctl({"no-such-command"}), 2, "atlasctl: ");
  // No server there: a server error, exit 1.
  ExpectOneErrorLine(testing::RunProcess({ATLASCTL_PATH, "--server", "127.0.0.1:1", "list"}), 1,
                     "atlasctl: list: UNAVAILABLE");
}

}  // namespace
}  // namespace atlas::client
