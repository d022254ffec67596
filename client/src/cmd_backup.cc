// atlasctl backup PATH
#include <signal.h>

#include <cerrno>
#include <filesystem>
#include <iostream>
#include <string_view>
#include <system_error>
#include <vector>

#include "cli_common.h"

namespace atlas::client {
namespace {

namespace fs = std::filesystem;

// The process id of an unfinished copy `PATH.tmp-PID` of `path`, or 0 for any other name.
pid_t PartialCopyOwner(const fs::path& path, const std::string& file_name) {
  const std::string prefix = path.filename().string() + ".tmp-";
  if (file_name.size() <= prefix.size() || file_name.compare(0, prefix.size(), prefix) != 0) {
    return 0;
  }
  const std::string_view digits = std::string_view(file_name).substr(prefix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string_view::npos) {
    return 0;
  }
  return static_cast<pid_t>(std::stol(std::string(digits)));
}

// Removes the unfinished copies of `path` that an atlasctl killed mid-backup left: those whose
// process is gone. A finished backup is renamed to `path` itself and never matches.
void RemoveStalePartialCopies(const std::string& path) {
  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code error;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    const pid_t owner = PartialCopyOwner(target, entry.path().filename().string());
    // EPERM: the process runs under another user; only ESRCH says it is gone.
    if (owner > 0 && ::kill(owner, 0) != 0 && errno == ESRCH) stale.push_back(entry.path());
  }
  for (const fs::path& file : stale) {
    if (fs::remove(file, error)) std::cerr << "backup: removed stale " << file.string() << "\n";
  }
}

int RunBackup(const GlobalOptions& globals, const std::string& path) {
  RemoveStalePartialCopies(path);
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
