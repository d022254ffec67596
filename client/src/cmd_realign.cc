// atlasctl realign SUBMAP: queue the full search again; prints the job id
#include <iostream>

#include "cli_common.h"

namespace atlas::client {
namespace {

int RunRealign(const GlobalOptions& globals, const std::string& submap_id) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<v1::Job> job = client->Realign(submap_id);
  if (!job.ok()) return ReportError("realign", job.status());
  std::cout << job->job_id() << std::endl;
  return kExitOk;
}

}  // namespace

void AddRealignCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  AddSubmapCommand(app, "realign",
                   "Queue the full alignment search again for a submap; prints the job id", globals,
                   outcome, RunRealign);
}

}  // namespace atlas::client
