// atlasctl anchor SUBMAP: make the submap its component's anchor (the component's frame)
#include <iostream>

#include "cli_common.h"

namespace atlas::client {
namespace {

int RunAnchor(const GlobalOptions& globals, const std::string& submap_id) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<v1::Component> component = client->SetAnchor(submap_id);
  if (!component.ok()) return ReportError("anchor", component.status());
  std::cout << "component " << component->component_id() << ": anchor "
            << component->anchor_submap_id() << (component->anchor_pinned() ? " (pinned)" : "")
            << ", " << component->submap_ids_size() << " submap(s)" << std::endl;
  return kExitOk;
}

}  // namespace

void AddAnchorCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  AddSubmapCommand(app, "anchor",
                   "Pin a submap as its component's anchor: poses are given in its frame", globals,
                   outcome, RunAnchor);
}

}  // namespace atlas::client
