// atlasctl get SUBMAP -o FILE [--version N]
#include <iostream>

#include "cli_common.h"

namespace atlas::client {
namespace {

struct GetOptions {
  std::string submap_id;
  std::string output;
  uint32_t version = 0;
};

int RunGet(const GlobalOptions& globals, const GetOptions& o) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  v1::SubmapInfo info;
  // Streamed straight to a temporary file next to the target, renamed when complete.
  const absl::Status written = WriteFileAtomically(o.output, [&](std::ostream& out) {
    absl::StatusOr<v1::SubmapInfo> got = client->GetSubmap(o.submap_id, o.version, out);
    if (got.ok()) info = *got;
    return got.status();
  });
  if (!written.ok()) return ReportError("get", written);
  std::cout << "wrote " << o.output << ": submap " << info.submap_id() << " version "
            << info.version() << ", " << info.byte_size() << " bytes" << std::endl;
  return kExitOk;
}

}  // namespace

void AddGetCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<GetOptions>();
  CLI::App* cmd = app.add_subcommand("get", "Download a stored submap, byte for byte");
  cmd->add_option("SUBMAP", options->submap_id, "Submap id")->required();
  cmd->add_option("-o,--output", options->output, "Output file")->required();
  cmd->add_option("--version", options->version, "Version (0 = latest)");
  cmd->callback([&globals, &outcome, options] { outcome.exit_code = RunGet(globals, *options); });
}

}  // namespace atlas::client
