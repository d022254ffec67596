// atlasctl edge list [--submap ID] [--json] | edge reject EDGE_ID | edge pin EDGE_ID |
// edge confirm EDGE_ID
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "atlas/client/graph_json.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

struct EdgeListOptions {
  std::string submap_id;
  bool json = false;
};

// "(x, y, z) m, angle deg": the translation and the rotation angle of T_from_to.
std::string TransformSummary(const v1::Matrix4& m) {
  if (m.m_size() != 16) return "identity";
  Eigen::Matrix3d rotation;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation(r, c) = m.m(r * 4 + c);
  }
  const double cosine = std::clamp((rotation.trace() - 1.0) / 2.0, -1.0, 1.0);
  return absl::StrFormat("(%.3f,%.3f,%.3f) m, %.2f deg", m.m(3), m.m(7), m.m(11),
                         std::acos(cosine) * 180.0 / M_PI);
}

std::string ScoresSummary(const v1::GraphEdge& edge) {
  std::vector<std::pair<std::string, double>> scores(edge.scores().begin(), edge.scores().end());
  std::sort(scores.begin(), scores.end());
  std::string out;
  for (const auto& [name, value] : scores) {
    absl::StrAppend(&out, out.empty() ? "" : " ", name, "=", absl::StrFormat("%.3g", value));
  }
  return out.empty() ? "-" : out;
}

void PrintEdgeTable(const std::vector<v1::GraphEdge>& edges) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"ID", "FROM", "TO", "METHOD", "STATUS", "PINNED", "TRANSFORM", "SCORES"});
  for (const v1::GraphEdge& e : edges) {
    rows.push_back({absl::StrCat(e.edge_id()),
                    absl::StrCat(e.from_submap_id(), " v", e.from_version()),
                    absl::StrCat(e.to_submap_id(), " v", e.to_version()), e.method(),
                    EdgeStatusName(e.status()), e.pinned() ? "yes" : "no",
                    TransformSummary(e.transform()), ScoresSummary(e)});
  }
  for (const std::string& line : TableLines(rows)) std::cout << line << "\n";
  std::cout.flush();
}

int RunEdgeList(const GlobalOptions& globals, const EdgeListOptions& o) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<std::vector<v1::GraphEdge>> edges = client->ListEdges(o.submap_id);
  if (!edges.ok()) return ReportError("edge list", edges.status());
  if (o.json) {
    std::cout << EdgesToJson(*edges) << std::endl;
  } else {
    PrintEdgeTable(*edges);
  }
  return kExitOk;
}

// reject / pin / confirm: one call on one edge, then one line saying what it is now. Confirming
// a suspect edge is pinning it: an admin's word, which the optimisation never leaves out.
int RunEdgeChange(const GlobalOptions& globals, const std::string& verb, int64_t edge_id) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<v1::GraphEdge> edge =
      verb == "reject" ? client->RejectEdge(edge_id) : client->PinEdge(edge_id);
  if (!edge.ok()) return ReportError("edge " + verb, edge.status());
  std::cout << "edge " << edge->edge_id() << " " << edge->from_submap_id() << " -> "
            << edge->to_submap_id() << ": " << EdgeStatusName(edge->status())
            << (edge->pinned() ? ", pinned" : "") << std::endl;
  return kExitOk;
}

void AddEdgeChange(CLI::App& edge, const std::string& verb, const std::string& help,
                   const GlobalOptions& globals, CommandOutcome& outcome) {
  auto edge_id = std::make_shared<int64_t>(0);
  CLI::App* cmd = edge.add_subcommand(verb, help);
  cmd->add_option("EDGE_ID", *edge_id, "Edge id (see atlasctl edge list)")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->callback([&globals, &outcome, verb, edge_id] {
    outcome.exit_code = RunEdgeChange(globals, verb, *edge_id);
  });
}

}  // namespace

void AddEdgeCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  CLI::App* edge = app.add_subcommand("edge", "Inspect and correct the atlas graph's edges");
  edge->require_subcommand(1);

  auto list_options = std::make_shared<EdgeListOptions>();
  CLI::App* list = edge->add_subcommand(
      "list", "Edges with id, ends, transform (T_from_to), method, status and scores");
  list->add_option("--submap", list_options->submap_id, "Only the edges touching this submap");
  list->add_flag("--json", list_options->json, "JSON: {\"edges\": [...]}");
  list->callback([&globals, &outcome, list_options] {
    outcome.exit_code = RunEdgeList(globals, *list_options);
  });

  AddEdgeChange(*edge, "reject", "Reject an edge: kept for inspection, never used again", globals,
                outcome);
  AddEdgeChange(*edge, "pin", "Pin an edge: protected from re-validation", globals, outcome);
  AddEdgeChange(*edge, "confirm",
                "Confirm a suspect edge: pinned, so the pose-graph optimisation uses it again",
                globals, outcome);
}

}  // namespace atlas::client
