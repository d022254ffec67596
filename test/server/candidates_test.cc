#include "atlas/server/candidates.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace atlas::server {
namespace {

struct Member {
  std::string id;
  std::string component;
  double resolution = 0.05;
};

GraphModel Graph(const std::vector<Member>& members) {
  GraphModel graph;
  int64_t time = 1000;
  for (const Member& member : members) {
    GraphModel::Node node;
    node.submap.submap_id = member.id;
    node.submap.version = 1;
    node.submap.resolution = member.resolution;
    node.submap.uploaded_unix_ms = time++;
    node.component_id = member.component;
    graph.node_index[member.id] = graph.nodes.size();
    graph.nodes.push_back(node);
  }
  return graph;
}

alignment::MapSignature Signature(std::vector<float> histogram) {
  alignment::MapSignature signature;
  signature.histogram = std::move(histogram);
  signature.extent = Eigen::Vector3d(10, 10, 3);
  signature.resolution = 0.05;
  return signature;
}

std::vector<std::string> Ids(const CandidateSelection& selection) {
  std::vector<std::string> ids;
  for (const Candidate& candidate : selection.chosen) ids.push_back(candidate.submap.submap_id);
  return ids;
}

TEST(CandidatesTest, OtherComponentsFirstThenSimilarityThenNewest) {
  // "new" already sits in component "c1" with "same1"; the others are apart.
  const GraphModel graph = Graph({{"same1", "c1"},
                                  {"far_alike", "c2"},
                                  {"far_unlike", "c3"},
                                  {"far_unknown_old", "c4"},
                                  {"far_unknown_new", "c5"},
                                  {"new", "c1"}});
  const alignment::MapSignature mine = Signature({0.5f, 0.5f, 0.0f, 0.0f});
  const std::map<std::string, alignment::MapSignature> known = {
      {"same1", mine}, {"far_alike", mine}, {"far_unlike", Signature({0.0f, 0.0f, 0.5f, 0.5f})}};
  const SignatureLookup lookup =
      [&](const storage::SubmapRecord& submap) -> std::optional<alignment::MapSignature> {
    const auto it = known.find(submap.submap_id);
    if (it == known.end()) return std::nullopt;
    return it->second;
  };
  storage::SubmapRecord submap = graph.nodes.back().submap;
  const CandidateSelection all = SelectCandidates(graph, submap, mine, lookup, 10);
  EXPECT_EQ(all.considered, 5u);
  EXPECT_EQ(Ids(all), (std::vector<std::string>{"far_alike", "far_unlike", "far_unknown_new",
                                                "far_unknown_old", "same1"}));
  EXPECT_TRUE(all.chosen.front().other_component);
  EXPECT_FALSE(all.chosen.back().other_component);

  const CandidateSelection capped = SelectCandidates(graph, submap, mine, lookup, 2);
  EXPECT_EQ(Ids(capped), (std::vector<std::string>{"far_alike", "far_unlike"}));
}

TEST(CandidatesTest, AbsurdResolutionRatiosAreSkipped) {
  const GraphModel graph = Graph(
      {{"fine", "a", 0.01}, {"close", "b", 0.08}, {"coarse", "c", 0.5}, {"new", "new", 0.05}});
  storage::SubmapRecord submap = graph.nodes.back().submap;
  const CandidateSelection selection = SelectCandidates(
      graph, submap, Signature({1.0f}),
      [](const storage::SubmapRecord&) { return std::optional<alignment::MapSignature>(); }, 10);
  EXPECT_EQ(Ids(selection), (std::vector<std::string>{"close"}));
  EXPECT_EQ(selection.skipped_resolution, 2u);
}

TEST(CandidatesTest, ASubmapNotYetInTheGraphIsItsOwnComponent) {
  const GraphModel graph = Graph({{"a", "a"}, {"b", "a"}});
  storage::SubmapRecord submap;
  submap.submap_id = "new";
  submap.resolution = 0.05;
  const CandidateSelection selection = SelectCandidates(
      graph, submap, Signature({1.0f}),
      [](const storage::SubmapRecord&) { return std::optional<alignment::MapSignature>(); }, 10);
  ASSERT_EQ(selection.chosen.size(), 2u);
  EXPECT_TRUE(selection.chosen[0].other_component);
  EXPECT_TRUE(selection.chosen[1].other_component);
}

TEST(CandidatesTest, APairWithARejectedEdgeIsNeverTriedAgain) {
  GraphModel graph = Graph({{"a", "a"}, {"b", "b"}, {"c", "c"}, {"new", "new"}});
  for (const auto& [from, to, status] :
       std::vector<std::tuple<std::string, std::string, storage::EdgeStatus>>{
           {"a", "new", storage::EdgeStatus::kRejected},
           {"new", "b", storage::EdgeStatus::kRejected},
           {"c", "new", storage::EdgeStatus::kSuperseded}}) {
    storage::EdgeRecord edge;
    edge.from_submap_id = from;
    edge.to_submap_id = to;
    edge.status = status;
    graph.edges.push_back(edge);
  }
  const CandidateSelection selection = SelectCandidates(
      graph, graph.nodes.back().submap, Signature({1.0f}),
      [](const storage::SubmapRecord&) { return std::optional<alignment::MapSignature>(); }, 10);
  EXPECT_EQ(Ids(selection), (std::vector<std::string>{"c"}));
  EXPECT_EQ(selection.skipped_rejected, 2u);
}

}  // namespace
}  // namespace atlas::server
