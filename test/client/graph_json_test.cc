#include "atlas/client/graph_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace atlas::client {
namespace {

void SetMatrix(v1::Matrix4& m, double tx) {
  for (int i = 0; i < 16; ++i) m.add_m(i % 5 == 0 ? 1.0 : 0.0);
  m.set_m(3, tx);
}

v1::GetGraphResponse SmallGraph() {
  v1::GetGraphResponse g;
  v1::GraphNode* a = g.add_nodes();
  a->set_submap_id("a");
  a->set_robot_id("r1");
  a->set_version(1);
  a->set_component_id("a");
  SetMatrix(*a->mutable_pose(), 0.0);
  v1::GraphNode* b = g.add_nodes();
  b->set_submap_id("b");
  b->set_robot_id("r2");
  b->set_version(3);
  b->set_component_id("a");
  SetMatrix(*b->mutable_pose(), 2.5);
  v1::GraphEdge* e = g.add_edges();
  e->set_edge_id(7);
  e->set_from_version(1);
  e->set_to_version(3);
  e->set_pinned(true);
  for (int i = 0; i < 36; ++i) e->add_information(i % 7 == 0 ? 100.0 : 0.0);
  e->set_created_unix_ms(1700000000000);
  e->set_from_submap_id("a");
  e->set_to_submap_id("b");
  SetMatrix(*e->mutable_transform(), 2.5);
  e->set_method("default");
  (*e->mutable_scores())["overlap"] = 0.4;
  e->set_status(v1::EDGE_STATUS_ACCEPTED);
  v1::GraphEdge* r = g.add_edges();
  r->set_from_submap_id("b");
  r->set_to_submap_id("a");
  r->set_status(v1::EDGE_STATUS_REJECTED);
  v1::GraphEdge* superseded = g.add_edges();
  superseded->set_status(v1::EDGE_STATUS_SUPERSEDED);
  superseded->set_superseded_by(7);
  g.add_edges()->set_status(v1::EDGE_STATUS_UNVERIFIED);
  v1::Component* c = g.add_components();
  c->set_component_id("a");
  c->set_anchor_submap_id("a");
  c->set_anchor_pinned(true);
  c->add_submap_ids("a");
  c->add_submap_ids("b");
  g.set_dot("digraph atlas { a -> b; }");
  return g;
}

TEST(GraphToJson, HasNodesEdgesAndComponentsWithTheContractFields) {
  const nlohmann::json j = nlohmann::json::parse(GraphToJson(SmallGraph()));
  ASSERT_TRUE(j.at("nodes").is_array());
  ASSERT_EQ(j.at("nodes").size(), 2u);
  const auto& b = j.at("nodes").at(1);
  EXPECT_EQ(b.at("id"), "b");
  EXPECT_EQ(b.at("robot"), "r2");
  EXPECT_EQ(b.at("component"), "a");
  EXPECT_EQ(b.at("version"), 3);
  ASSERT_EQ(b.at("pose").size(), 16u);
  EXPECT_DOUBLE_EQ(b.at("pose").at(3).get<double>(), 2.5);  // row-major: row 0, column 3

  ASSERT_EQ(j.at("edges").size(), 4u);
  const auto& e = j.at("edges").at(0);
  EXPECT_EQ(e.at("id"), 7);
  EXPECT_EQ(e.at("from_version"), 1);
  EXPECT_EQ(e.at("to_version"), 3);
  EXPECT_EQ(e.at("pinned"), true);
  ASSERT_EQ(e.at("information").size(), 36u);
  EXPECT_DOUBLE_EQ(e.at("information").at(7).get<double>(), 100.0);
  EXPECT_EQ(e.at("created_unix_ms"), 1700000000000);
  EXPECT_EQ(e.at("from"), "a");
  EXPECT_EQ(e.at("to"), "b");
  EXPECT_EQ(e.at("status"), "accepted");
  EXPECT_EQ(e.at("method"), "default");
  EXPECT_DOUBLE_EQ(e.at("scores").at("overlap").get<double>(), 0.4);
  ASSERT_EQ(e.at("transform").size(), 16u);
  EXPECT_DOUBLE_EQ(e.at("transform").at(3).get<double>(), 2.5);
  const auto& rejected = j.at("edges").at(1);
  EXPECT_EQ(rejected.at("status"), "rejected");
  EXPECT_TRUE(rejected.at("information").empty());  // unknown
  EXPECT_EQ(j.at("edges").at(2).at("status"), "superseded");
  EXPECT_EQ(j.at("edges").at(2).at("superseded_by"), 7);
  EXPECT_EQ(j.at("edges").at(3).at("status"), "unverified");
  EXPECT_TRUE(rejected.at("scores").is_object());
  // An absent matrix is proto3's empty message: shown as the identity, still 16 numbers.
  ASSERT_EQ(rejected.at("transform").size(), 16u);
  EXPECT_DOUBLE_EQ(rejected.at("transform").at(0).get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(rejected.at("transform").at(1).get<double>(), 0.0);

  ASSERT_EQ(j.at("components").size(), 1u);
  EXPECT_EQ(j.at("components").at(0).at("anchor"), "a");
  EXPECT_EQ(j.at("components").at(0).at("anchor_pinned"), true);
  EXPECT_EQ(j.at("components").at(0).at("submaps").size(), 2u);
}

TEST(EdgesToJson, SameEdgeFieldsAsTheGraph) {
  const v1::GetGraphResponse graph = SmallGraph();
  const std::vector<v1::GraphEdge> edges(graph.edges().begin(), graph.edges().end());
  const nlohmann::json j = nlohmann::json::parse(EdgesToJson(edges));
  ASSERT_EQ(j.at("edges").size(), 4u);
  EXPECT_EQ(j.at("edges"), nlohmann::json::parse(GraphToJson(graph)).at("edges"));
  for (const char* field : {"id", "from", "to", "transform", "method", "status", "scores"}) {
    EXPECT_TRUE(j.at("edges").at(0).contains(field)) << field;
  }
  EXPECT_TRUE(nlohmann::json::parse(EdgesToJson({}, -1)).at("edges").empty());
}

TEST(GraphToJson, EmptyGraphHasEmptyArrays) {
  const nlohmann::json j = nlohmann::json::parse(GraphToJson(v1::GetGraphResponse(), -1));
  EXPECT_TRUE(j.at("nodes").empty());
  EXPECT_TRUE(j.at("edges").empty());
  EXPECT_TRUE(j.at("components").empty());
}

}  // namespace
}  // namespace atlas::client
