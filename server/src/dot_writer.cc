#include "atlas/server/dot_writer.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include "atlas/common/printable.h"
#include "atlas/server/edge_quality.h"

namespace atlas::server {
namespace {

using common::Printable;

// A DOT double-quoted string: quotes and backslashes escaped, line breaks as DOT's \n. Data
// (ids, names) goes through Printable first, so only the writer's own line breaks remain.
std::string Quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string FormatScore(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// Pastel fills (ColorBrewer Set3) that keep black labels readable; robots beyond them reuse
// colours in order.
constexpr const char* kRobotColours[] = {"#8dd3c7", "#ffffb3", "#bebada", "#fb8072",
                                         "#80b1d3", "#fdb462", "#b3de69", "#fccde5",
                                         "#d9d9d9", "#bc80bd", "#ccebc5", "#ffed6f"};
constexpr size_t kColourCount = sizeof(kRobotColours) / sizeof(kRobotColours[0]);

// Robot id -> fill colour, in order of the robots' first submap.
std::map<std::string, std::string> RobotColours(const GraphModel& graph,
                                                std::vector<std::string>* robots) {
  std::map<std::string, std::string> colours;
  for (const auto& node : graph.nodes) {
    const std::string& robot = node.submap.robot_id;
    if (colours.count(robot) > 0) continue;
    colours[robot] = kRobotColours[robots->size() % kColourCount];
    robots->push_back(robot);
  }
  return colours;
}

std::string NodeName(size_t index) { return "s" + std::to_string(index); }

std::string StatusWord(storage::EdgeStatus status) {
  switch (status) {
    case storage::EdgeStatus::kAccepted:
      return "accepted";
    case storage::EdgeStatus::kRejected:
      return "rejected";
    case storage::EdgeStatus::kSuperseded:
      return "superseded";
    case storage::EdgeStatus::kUnverified:
      return "unverified";
  }
  return "unknown";
}

// "#id method[, status][, pinned]" then the scores that say how good the edge is: verification
// and overlap when the edge has them, else its first three scores.
std::string EdgeLabel(const storage::EdgeRecord& edge, const storage::SuspectEdge* suspect) {
  std::string label = "#" + std::to_string(edge.edge_id) + " " + Printable(edge.method);
  if (suspect != nullptr) {
    label += ", suspect (" + FormatScore(suspect->rotation_deg) + " deg, " +
             FormatScore(suspect->translation_m) + " m)";
  } else if (edge.status != storage::EdgeStatus::kAccepted) {
    label += ", " + StatusWord(edge.status);
  }
  if (edge.pinned) label += ", pinned";
  std::string scores;
  for (const char* key : {kVerificationScoreKey, "overlap"}) {
    const auto it = edge.scores.find(key);
    if (it != edge.scores.end())
      scores += "\n" + Printable(it->first) + " " + FormatScore(it->second);
  }
  if (scores.empty()) {
    int shown = 0;
    for (auto it = edge.scores.begin(); it != edge.scores.end() && shown < 3; ++it, ++shown) {
      scores += "\n" + Printable(it->first) + "=" + FormatScore(it->second);
    }
  }
  return label + scores;
}

std::string EdgeStyle(const GraphModel& graph, size_t index) {
  if (graph.SuspectOf(graph.edges[index].edge_id) != nullptr) {
    return "style=dashed, penwidth=2, color=red, fontcolor=red";
  }
  switch (graph.edges[index].status) {
    case storage::EdgeStatus::kAccepted:
      return graph.IsTreeEdge(index) ? "style=bold" : "style=solid";
    case storage::EdgeStatus::kUnverified:
      return "style=dashed, color=darkorange, fontcolor=darkorange";
    case storage::EdgeStatus::kSuperseded:
      return "style=dotted, color=grey, fontcolor=grey";
    case storage::EdgeStatus::kRejected:
      return "style=dashed, color=grey, fontcolor=grey";
  }
  return "style=solid";
}

void WriteComponent(const GraphModel& graph, const GraphModel::ComponentInfo& component,
                    int cluster, const std::map<std::string, std::string>& colours,
                    std::ostringstream& dot) {
  dot << "  subgraph cluster_" << cluster << " {\n";
  dot << "    label=" << Quote("component " + Printable(component.component_id)) << ";\n";
  for (const auto& submap_id : component.submap_ids) {
    const size_t index = graph.node_index.at(submap_id);
    const GraphModel::Node& node = graph.nodes[index];
    std::string label = Printable(submap_id) + "\nrobot " + Printable(node.submap.robot_id) +
                        ", v" + std::to_string(node.submap.version);
    const bool anchor = submap_id == component.anchor_submap_id;
    if (anchor) label += component.anchor_pinned ? "\nanchor (pinned)" : "\nanchor";
    dot << "    " << NodeName(index) << " [label=" << Quote(label)
        << ", fillcolor=" << Quote(colours.at(node.submap.robot_id))
        << (anchor ? ", penwidth=3, fontname=\"Helvetica-Bold\"" : "") << "];\n";
  }
  dot << "  }\n";
}

void WriteLegend(const std::vector<std::string>& robots,
                 const std::map<std::string, std::string>& colours, std::ostringstream& dot) {
  if (robots.empty()) return;
  dot << "  subgraph cluster_legend {\n    label=\"robots\";\n    style=dashed;\n";
  for (size_t i = 0; i < robots.size(); ++i) {
    dot << "    legend_" << i << " [label=" << Quote("robot " + Printable(robots[i]))
        << ", fillcolor=" << Quote(colours.at(robots[i])) << "];\n";
  }
  dot << "  }\n";
}

}  // namespace

std::string WriteDot(const GraphModel& graph) {
  std::ostringstream dot;
  dot << "digraph atlas {\n  rankdir=LR;\n"
      << "  node [shape=box, style=\"rounded,filled\", fontname=\"Helvetica\"];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  std::vector<std::string> robots;
  const std::map<std::string, std::string> colours = RobotColours(graph, &robots);
  int cluster = 0;
  for (const auto& component : graph.components) {
    WriteComponent(graph, component, cluster++, colours, dot);
  }
  WriteLegend(robots, colours, dot);
  for (size_t i = 0; i < graph.edges.size(); ++i) {
    const storage::EdgeRecord& edge = graph.edges[i];
    const auto from = graph.node_index.find(edge.from_submap_id);
    const auto to = graph.node_index.find(edge.to_submap_id);
    if (from == graph.node_index.end() || to == graph.node_index.end()) continue;
    dot << "  " << NodeName(from->second) << " -> " << NodeName(to->second)
        << " [label=" << Quote(EdgeLabel(edge, graph.SuspectOf(edge.edge_id))) << ", "
        << EdgeStyle(graph, i) << "];\n";
  }
  dot << "}\n";
  return dot.str();
}

}  // namespace atlas::server
