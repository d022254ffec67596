// The admin subcommands (edge list / reject / pin, link, anchor, realign) and the graph JSON and
// DOT they change, run as the real atlasctl against a real atlasd on 127.0.0.1.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "atlasctl_fixture.h"

namespace atlas::client {
namespace {

using testing::Lines;
using testing::ProcessResult;

const std::string kDataDir = ATLAS_TEST_DATA_DIR;
// T_a_b: b's coordinates -> a's frame, 90 degrees about z and 5 m along x.
constexpr const char* kTransform = "0 -1 0 5  1 0 0 0  0 0 1 0.5  0 0 0 1";

Eigen::Matrix4d Expected() {
  Eigen::Matrix4d m;
  m << 0, -1, 0, 5, 1, 0, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1;
  return m;
}

class AtlasctlAdmin : public AtlasctlTest {
 protected:
  static void SetUpTestSuite() {
    AtlasctlTest::SetUpTestSuite();
    if (port_.empty()) return;
    Ctl({"upload", "--robot", "r1", "--id", "a", kDataDir + "/geb079.bt"});
    Ctl({"upload", "--robot", "r2", "--id", "b", kDataDir + "/fr_078_tidyup.bt"});
    Ctl({"jobs", "--wait", "--timeout", "600"}, 700);
  }

  static nlohmann::json JsonOf(const std::vector<std::string>& args) {
    const ProcessResult r = Ctl(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  }
  static nlohmann::json EdgeById(const nlohmann::json& edges, int64_t id) {
    for (const auto& e : edges) {
      if (e.at("id").get<int64_t>() == id) return e;
    }
    return nlohmann::json();
  }
  static nlohmann::json NodeById(const nlohmann::json& graph, const std::string& id) {
    for (const auto& n : graph.at("nodes")) {
      if (n.at("id") == id) return n;
    }
    return nlohmann::json();
  }
  // `link a b`: the printed edge id.
  static int64_t LinkAB() {
    const ProcessResult link = Ctl({"link", "a", "b", "--transform", kTransform});
    EXPECT_EQ(link.exit_code, 0) << link.err;
    EXPECT_EQ(Lines(link.out).size(), 1u) << link.out;
    EXPECT_EQ(link.out.find_first_not_of("0123456789\n"), std::string::npos) << link.out;
    return link.exit_code == 0 ? std::stoll(link.out) : 0;
  }
};

TEST_F(AtlasctlAdmin, LinkListPinAnchorRejectRealign) {
  const int64_t id = LinkAB();
  ASSERT_GT(id, 0);

  // edge list --json: the contract fields, exactly as stored.
  const nlohmann::json edge = EdgeById(JsonOf({"edge", "list", "--json"}).at("edges"), id);
  ASSERT_TRUE(edge.is_object());
  EXPECT_EQ(edge.at("from"), "a");
  EXPECT_EQ(edge.at("to"), "b");
  EXPECT_EQ(edge.at("method"), "manual");
  EXPECT_EQ(edge.at("status"), "accepted");
  EXPECT_TRUE(edge.at("scores").is_object());
  EXPECT_TRUE(edge.at("pinned").get<bool>());
  EXPECT_LT((MatrixOf(edge.at("transform")) - Expected()).norm(), 1e-12) << edge.dump();
  EXPECT_TRUE(
      EdgeById(JsonOf({"edge", "list", "--submap", "b", "--json"}).at("edges"), id).is_object());
  const ProcessResult table = Ctl({"edge", "list", "--submap", "a"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  ASSERT_GE(Lines(table.out).size(), 2u) << table.out;
  EXPECT_EQ(Lines(table.out)[0].rfind("ID", 0), 0u);
  EXPECT_NE(table.out.find("manual"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("(5.000,0.000,0.500) m, 90.00 deg"), std::string::npos) << table.out;

  // The graph places b by the link, in a's frame.
  nlohmann::json graph = JsonOf({"graph", "--format", "json"});
  ASSERT_TRUE(NodeById(graph, "b").is_object());
  EXPECT_EQ(NodeById(graph, "b").at("component"), "a");
  EXPECT_LT((MatrixOf(NodeById(graph, "b").at("pose")) - Expected()).norm(), 1e-9);
  const nlohmann::json graph_edge = EdgeById(graph.at("edges"), id);
  EXPECT_EQ(graph_edge.at("method"), "manual");
  EXPECT_EQ(graph_edge.at("status"), "accepted");

  // anchor b: the component takes b's frame.
  const ProcessResult anchor = Ctl({"anchor", "b"});
  ASSERT_EQ(anchor.exit_code, 0) << anchor.err;
  EXPECT_NE(anchor.out.find("anchor b (pinned)"), std::string::npos) << anchor.out;
  graph = JsonOf({"graph", "--format", "json"});
  EXPECT_EQ(NodeById(graph, "a").at("component"), "b");
  EXPECT_LT((MatrixOf(NodeById(graph, "a").at("pose")) - Expected().inverse()).norm(), 1e-9);
  bool pinned_component = false;
  for (const auto& c : graph.at("components")) {
    pinned_component |= c.at("anchor") == "b" && c.at("anchor_pinned").get<bool>();
  }
  EXPECT_TRUE(pinned_component) << graph.at("components").dump();
  const ProcessResult dot = Ctl({"graph", "--format", "dot"});
  ASSERT_EQ(dot.exit_code, 0) << dot.err;
  EXPECT_NE(dot.out.find("anchor (pinned)"), std::string::npos) << dot.out;
  EXPECT_NE(dot.out.find("cluster_legend"), std::string::npos) << dot.out;
  EXPECT_NE(dot.out.find("#" + std::to_string(id) + " manual, pinned"), std::string::npos)
      << dot.out;
  const ProcessResult svg = Ctl({"graph", "--format", "svg"});
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_NE(svg.out.find("#8dd3c7"), std::string::npos);   // robot r1's fill
  EXPECT_NE(svg.out.find("robot r2"), std::string::npos);  // the legend

  const ProcessResult pin = Ctl({"edge", "pin", std::to_string(id)});
  ASSERT_EQ(pin.exit_code, 0) << pin.err;
  EXPECT_NE(pin.out.find("accepted, pinned"), std::string::npos) << pin.out;

  // reject: kept, shown as rejected, and a and b fall apart again.
  const ProcessResult reject = Ctl({"edge", "reject", std::to_string(id)});
  ASSERT_EQ(reject.exit_code, 0) << reject.err;
  EXPECT_NE(reject.out.find("rejected"), std::string::npos) << reject.out;
  graph = JsonOf({"graph", "--format", "json"});
  EXPECT_EQ(EdgeById(graph.at("edges"), id).at("status"), "rejected");
  EXPECT_NE(NodeById(graph, "a").at("component"), NodeById(graph, "b").at("component"));

  // realign: prints the id of the job it queued.
  const ProcessResult realign = Ctl({"realign", "a"});
  ASSERT_EQ(realign.exit_code, 0) << realign.err;
  ASSERT_EQ(Lines(realign.out).size(), 1u);
  ASSERT_EQ(realign.out.find_first_not_of("0123456789\n"), std::string::npos) << realign.out;
  const uint64_t job_id = std::stoull(realign.out);
  bool found = false;
  const nlohmann::json jobs = JsonOf({"jobs", "--json"});
  for (const auto& job : jobs.at("jobs")) {
    if (job.at("id").get<uint64_t>() != job_id) continue;
    found = true;
    EXPECT_EQ(job.at("kind"), "realign");
    EXPECT_EQ(job.at("submap"), "a");
  }
  EXPECT_TRUE(found);
}

TEST_F(AtlasctlAdmin, ErrorsAreOneLineWithTheDocumentedExitCodes) {
  ExpectOneErrorLine(Ctl({"link", "a", "b", "--transform", "1 2 3"}), 2,
                     "atlasctl: link: --transform: expected 16 numbers");
  ExpectOneErrorLine(Ctl({"link", "a", "b"}), 2, "atlasctl: link: ");
  ExpectOneErrorLine(Ctl({"link", "a", "nope", "--transform", kTransform}), 1,
                     "atlasctl: link: NOT_FOUND: to submap 'nope' not found");
  ExpectOneErrorLine(Ctl({"link", "a", "a", "--transform", kTransform}), 1,
                     "atlasctl: link: INVALID_ARGUMENT");
  ExpectOneErrorLine(Ctl({"edge", "reject", "abc"}), 2, "atlasctl: edge: ");
  ExpectOneErrorLine(Ctl({"edge", "pin", "0"}), 2, "atlasctl: edge: ");
  ExpectOneErrorLine(Ctl({"edge", "reject", "987654"}), 1, "atlasctl: edge reject: NOT_FOUND");
  ExpectOneErrorLine(Ctl({"edge", "list", "--submap", "nope"}), 1,
                     "atlasctl: edge list: NOT_FOUND");
  ExpectOneErrorLine(Ctl({"edge"}), 2, "atlasctl: edge: ");
  ExpectOneErrorLine(Ctl({"anchor", "nope"}), 1, "atlasctl: anchor: NOT_FOUND");
  ExpectOneErrorLine(Ctl({"realign", "nope"}), 1, "atlasctl: realign: NOT_FOUND");
}

}  // namespace
}  // namespace atlas::client
