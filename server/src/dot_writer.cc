#include "atlas/server/dot_writer.h"

#include <cstdio>
#include <sstream>

#include "atlas/common/printable.h"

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

}  // namespace

std::string WriteDot(const GraphModel& graph) {
  std::ostringstream dot;
  dot << "digraph atlas {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  int cluster = 0;
  for (const auto& component : graph.components) {
    dot << "  subgraph cluster_" << cluster++ << " {\n";
    dot << "    label=" << Quote("component " + Printable(component.component_id)) << ";\n";
    for (const auto& submap_id : component.submap_ids) {
      const GraphModel::Node* node = graph.FindNode(submap_id);
      std::string label = Printable(submap_id);
      if (node != nullptr) {
        label += "\nrobot " + Printable(node->submap.robot_id) + ", v" +
                 std::to_string(node->submap.version);
      }
      dot << "    " << Quote(Printable(submap_id)) << " [label=" << Quote(label)
          << (submap_id == component.anchor_submap_id ? ", penwidth=2" : "") << "];\n";
    }
    dot << "  }\n";
  }
  for (const auto& edge : graph.edges) {
    std::string label = Printable(edge.method);
    for (const auto& [name, value] : edge.scores) {
      label += "\n" + Printable(name) + "=" + FormatScore(value);
    }
    dot << "  " << Quote(Printable(edge.from_submap_id)) << " -> "
        << Quote(Printable(edge.to_submap_id)) << " [label=" << Quote(label);
    if (edge.status == storage::EdgeStatus::kRejected) dot << ", style=dashed, color=grey";
    dot << "];\n";
  }
  dot << "}\n";
  return dot.str();
}

}  // namespace atlas::server
