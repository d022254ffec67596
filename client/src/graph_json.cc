#include "atlas/client/graph_json.h"

#include <nlohmann/json.hpp>

namespace atlas::client {
namespace {

// A missing or malformed matrix is passed on as it came (scripts should see what the server
// sent), except that an empty one becomes the identity it stands for in proto3.
nlohmann::json MatrixJson(const v1::Matrix4& m) {
  nlohmann::json out = nlohmann::json::array();
  if (m.m_size() == 0) {
    for (int i = 0; i < 16; ++i) out.push_back(i % 5 == 0 ? 1.0 : 0.0);
    return out;
  }
  for (const double v : m.m()) out.push_back(v);
  return out;
}

nlohmann::json EdgeJson(const v1::GraphEdge& e) {
  nlohmann::json scores = nlohmann::json::object();
  for (const auto& [name, value] : e.scores()) scores[name] = value;
  nlohmann::json information = nlohmann::json::array();
  for (const double v : e.information()) information.push_back(v);
  return {{"id", e.edge_id()},
          {"from", e.from_submap_id()},
          {"to", e.to_submap_id()},
          {"transform", MatrixJson(e.transform())},
          {"method", e.method()},
          {"status", EdgeStatusName(e.status())},
          {"scores", scores},
          {"from_version", e.from_version()},
          {"to_version", e.to_version()},
          {"pinned", e.pinned()},
          {"information", information},
          {"superseded_by", e.superseded_by()},
          {"created_unix_ms", e.created_unix_ms()},
          {"suspect_rotation_deg", e.suspect_rotation_deg()},
          {"suspect_translation_m", e.suspect_translation_m()}};
}

}  // namespace

std::string EdgeStatusName(v1::EdgeStatus status) {
  switch (status) {
    case v1::EDGE_STATUS_ACCEPTED:
      return "accepted";
    case v1::EDGE_STATUS_REJECTED:
      return "rejected";
    case v1::EDGE_STATUS_SUPERSEDED:
      return "superseded";
    case v1::EDGE_STATUS_UNVERIFIED:
      return "unverified";
    case v1::EDGE_STATUS_SUSPECT:
      return "suspect";
    default:
      return "unspecified";
  }
}

std::string GraphToJson(const v1::GetGraphResponse& graph, int indent) {
  nlohmann::json root;
  root["nodes"] = nlohmann::json::array();
  for (const v1::GraphNode& n : graph.nodes()) {
    root["nodes"].push_back({{"id", n.submap_id()},
                             {"robot", n.robot_id()},
                             {"version", n.version()},
                             {"component", n.component_id()},
                             {"pose", MatrixJson(n.pose())},
                             {"pose_optimised", n.pose_optimised()}});
  }
  root["edges"] = nlohmann::json::array();
  for (const v1::GraphEdge& e : graph.edges()) root["edges"].push_back(EdgeJson(e));
  root["components"] = nlohmann::json::array();
  for (const v1::Component& c : graph.components()) {
    nlohmann::json submaps = nlohmann::json::array();
    for (const std::string& id : c.submap_ids()) submaps.push_back(id);
    root["components"].push_back({{"id", c.component_id()},
                                  {"anchor", c.anchor_submap_id()},
                                  {"anchor_pinned", c.anchor_pinned()},
                                  {"poses_optimised", c.poses_optimised()},
                                  {"submaps", submaps}});
  }
  root["pose_version"] = graph.pose_version();
  return root.dump(indent);
}

std::string EdgesToJson(const std::vector<v1::GraphEdge>& edges, int indent) {
  nlohmann::json root = {{"edges", nlohmann::json::array()}};
  for (const v1::GraphEdge& e : edges) root["edges"].push_back(EdgeJson(e));
  return root.dump(indent);
}

}  // namespace atlas::client
