// Shared pieces of the atlasctl subcommands: global options (server, token, TLS), exit codes,
// the one-line error report, and file I/O (only client/ touches files).
//
// Thread safety: free functions; GlobalOptions is a value type.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/client/atlas_client.h"

namespace atlas::client {

// Exit codes scripts rely on.
constexpr int kExitOk = 0;
constexpr int kExitError = 1;  // server error, file error
constexpr int kExitUsage = 2;  // bad arguments

struct GlobalOptions {
  std::string server = "127.0.0.1:50051";  // HOST:PORT; --server, else env ATLAS_SERVER
  double rpc_timeout_seconds = 600.0;      // per call, seconds
  std::string token;                       // bearer token; --token, else env ATLAS_TOKEN
  bool tls = false;                        // --tls: TLS verified by the system's CAs
  std::string tls_ca_pem;                  // contents of --tls-ca FILE (env ATLAS_TLS_CA)
  std::string tls_cert_pem;                // contents of --tls-cert FILE (mTLS)
  std::string tls_key_pem;                 // contents of --tls-key FILE (mTLS)
};

// --server, --rpc-timeout, --token and the --tls options on the top-level app. The TLS files
// are read while parsing: one that cannot be read is a usage error naming it.
void AddGlobalOptions(CLI::App& app, GlobalOptions& globals);

// The outcome of a subcommand's callback, read by main after parsing.
struct CommandOutcome {
  int exit_code = kExitOk;
};

// Prints "atlasctl: COMMAND: CODE: message" as one line on stderr; returns kExitError.
int ReportError(std::string_view command, const absl::Status& status);
// Prints "atlasctl: COMMAND: message" as one line on stderr; returns kExitUsage.
int ReportUsage(std::string_view command, std::string_view message);

std::unique_ptr<AtlasClient> MakeClient(const GlobalOptions& globals);

// Whole-file I/O. NOT_FOUND / PERMISSION_DENIED / DATA_LOSS naming the path.
absl::StatusOr<std::string> ReadFileBytes(const std::string& path);
// Writes to PATH.tmp-PID and renames, so that a failed write leaves no half file behind.
absl::Status WriteFileBytes(const std::string& path, std::string_view bytes);
// The same for a stream: `write` fills PATH.tmp-PID, which is renamed over PATH only when
// `write` and the file both succeeded; otherwise it is removed and PATH is left as it was.
// NOT_FOUND when PATH's directory does not exist (checked before `write` runs),
// PERMISSION_DENIED when it cannot be written, DATA_LOSS when the write fails, or the status of
// `write`.
absl::Status WriteFileAtomically(const std::string& path,
                                 const std::function<absl::Status(std::ostream&)>& write);

bool StdoutIsTty();
bool StderrIsTty();

// "2026-12-13 14:31:44Z" (UTC) for unix milliseconds; "-" for 0.
std::string FormatUnixMs(int64_t unix_ms);

// Rows (the first is the header) as aligned text lines, columns two spaces apart and as wide as
// their widest cell; no trailing newline.
std::vector<std::string> TableLines(const std::vector<std::vector<std::string>>& rows);

// Registers `NAME SUBMAP` (one required submap id); its callback stores run(globals, id).
using SubmapCommandRun = std::function<int(const GlobalOptions&, const std::string& submap_id)>;
void AddSubmapCommand(CLI::App& app, const std::string& name, const std::string& help,
                      const GlobalOptions& globals, CommandOutcome& outcome, SubmapCommandRun run);

// Registration of each subcommand (one file each). The callback stores its exit code in
// `outcome`.
void AddUploadCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddListCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddGetCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddDeleteCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddRegionCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddGridCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddRenderCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddGraphCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddJobsCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddStatusCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddAlignCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddMergeCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddTokenCommand(CLI::App& app, CommandOutcome& outcome);
void AddEdgeCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddLinkCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddRealignCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddAnchorCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);
void AddBackupCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome);

}  // namespace atlas::client
