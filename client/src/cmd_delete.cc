// atlasctl delete SUBMAP
#include <iostream>

#include "cli_common.h"

namespace atlas::client {
namespace {

int RunDelete(const GlobalOptions& globals, const std::string& submap_id) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<v1::DeleteSubmapResponse> response = client->DeleteSubmap(submap_id);
  if (!response.ok()) return ReportError("delete", response.status());
  std::cout << "deleted " << submap_id << ": " << response->deleted_versions() << " version(s), "
            << response->deleted_edges() << " edge(s)" << std::endl;
  return kExitOk;
}

}  // namespace

void AddDeleteCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  AddSubmapCommand(app, "delete", "Delete a submap (every version) and its edges", globals, outcome,
                   RunDelete);
}

}  // namespace atlas::client
