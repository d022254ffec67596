// atlasctl backup PATH
#include <iostream>

#include "cli_common.h"

namespace atlas::client {
namespace {

int RunBackup(const GlobalOptions& globals, const std::string& path) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  v1::BackupInfo info;
  // PATH appears only once the whole copy has arrived; a failed call leaves it as it was.
  const absl::Status written = WriteFileAtomically(path, [&](std::ostream& out) {
    absl::StatusOr<v1::BackupInfo> got = client->Backup(out);
    if (got.ok()) info = *got;
    return got.status();
  });
  if (!written.ok()) return ReportError("backup", written);
  std::cout << "backup: " << info.byte_size() << " bytes written to " << path << std::endl;
  return kExitOk;
}

}  // namespace

void AddBackupCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "backup", "Write an online copy of atlasd's database to PATH (admin token)");
  cmd->add_option("PATH", *path, "Destination file (replaced only by a complete copy)")->required();
  cmd->callback([&globals, &outcome, path] { outcome.exit_code = RunBackup(globals, *path); });
}

}  // namespace atlas::client
