// atlasctl link A B --transform "16 numbers": a manual edge T_A_B (B's coordinates -> A's frame)
#include <iostream>

#include "absl/strings/str_cat.h"
#include "atlas/alignment/frames.h"
#include "atlas/client/matrix_args.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

struct LinkOptions {
  std::string from_submap_id;
  std::string to_submap_id;
  std::string transform;
};

int RunLink(const GlobalOptions& globals, const LinkOptions& o) {
  constexpr const char* kCmd = "link";
  absl::StatusOr<Eigen::Matrix4d> T_from_to = ParseRigidTransform(o.transform);
  if (!T_from_to.ok()) {
    return ReportUsage(kCmd, absl::StrCat("--transform: ", T_from_to.status().message()));
  }
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<v1::GraphEdge> edge = client->LinkSubmaps(
      o.from_submap_id, o.to_submap_id, alignment::RowMajorFromMatrix(*T_from_to));
  if (!edge.ok()) return ReportError(kCmd, edge.status());
  std::cout << edge->edge_id() << std::endl;
  return kExitOk;
}

}  // namespace

void AddLinkCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<LinkOptions>();
  CLI::App* cmd = app.add_subcommand(
      "link", "Link two submaps by hand (a manual, pinned edge); prints the edge id");
  cmd->add_option("A", options->from_submap_id, "Submap whose frame the transform maps into")
      ->required();
  cmd->add_option("B", options->to_submap_id, "Submap whose coordinates the transform maps")
      ->required();
  cmd->add_option("--transform", options->transform,
                  "T_A_B: 16 numbers row-major, B's coordinates -> A's frame")
      ->required();
  cmd->callback([&globals, &outcome, options] { outcome.exit_code = RunLink(globals, *options); });
}

}  // namespace atlas::client
