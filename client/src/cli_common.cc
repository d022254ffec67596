#include "cli_common.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "absl/strings/str_cat.h"

namespace atlas::client {
namespace {

// Scripts read exactly one line: fold any newline the message carries.
std::string OneLine(std::string out) {
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

}  // namespace

int ReportError(std::string_view command, const absl::Status& status) {
  std::cerr << "atlasctl: " << command << ": " << absl::StatusCodeToString(status.code()) << ": "
            << OneLine(std::string(status.message())) << std::endl;
  return kExitError;
}

int ReportUsage(std::string_view command, std::string_view message) {
  std::cerr << "atlasctl: " << command << ": " << OneLine(std::string(message)) << std::endl;
  return kExitUsage;
}

namespace {

// An option naming a PEM file whose contents land in `pem` as soon as it is parsed.
CLI::Option* AddPemFileOption(CLI::App& app, const std::string& name, std::string& pem,
                              const std::string& description) {
  return app.add_option_function<std::string>(
      name,
      [name, &pem](const std::string& path) {
        auto bytes = ReadFileBytes(path);
        if (!bytes.ok()) throw CLI::ValidationError(name, std::string(bytes.status().message()));
        pem = std::move(*bytes);
      },
      description);
}

}  // namespace

void AddGlobalOptions(CLI::App& app, GlobalOptions& globals) {
  app.add_option("--server", globals.server, "atlasd address HOST:PORT")
      ->envname("ATLAS_SERVER")
      ->capture_default_str();
  app.add_option("--rpc-timeout", globals.rpc_timeout_seconds, "Deadline of each call, seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--token", globals.token, "Bearer token sent with every call (atlasd auth: on)")
      ->envname("ATLAS_TOKEN");
  app.add_flag("--tls", globals.tls, "Use TLS, verifying atlasd by the system's CAs");
  AddPemFileOption(app, "--tls-ca", globals.tls_ca_pem,
                   "Use TLS, verifying atlasd by the CA certificates (PEM) in FILE")
      ->envname("ATLAS_TLS_CA");
  CLI::Option* cert = AddPemFileOption(app, "--tls-cert", globals.tls_cert_pem,
                                       "Client certificate (PEM) for atlasd that require one");
  CLI::Option* key =
      AddPemFileOption(app, "--tls-key", globals.tls_key_pem, "Private key (PEM) of --tls-cert");
  cert->needs(key);
  key->needs(cert);
}

std::unique_ptr<AtlasClient> MakeClient(const GlobalOptions& globals) {
  AtlasClientParams params;
  params.target = globals.server;
  params.rpc_timeout_seconds = globals.rpc_timeout_seconds;
  params.token = globals.token;
  params.tls = globals.tls;
  params.tls_ca_pem = globals.tls_ca_pem;
  params.tls_cert_pem = globals.tls_cert_pem;
  params.tls_key_pem = globals.tls_key_pem;
  return std::make_unique<AtlasClient>(params);
}

absl::StatusOr<std::string> ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    const std::string reason = absl::StrCat("cannot open '", path, "': ", std::strerror(err));
    if (err == ENOENT) return absl::NotFoundError(reason);
    if (err == EACCES) return absl::PermissionDeniedError(reason);
    return absl::UnavailableError(reason);
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("reading '", path, "' failed"));
  return std::move(buffer).str();
}

absl::Status WriteFileAtomically(const std::string& path,
                                 const std::function<absl::Status(std::ostream&)>& write) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (!dir.empty() && !std::filesystem::is_directory(dir, error)) {
    return absl::NotFoundError(
        absl::StrCat("cannot write '", path, "': directory '", dir.string(), "' does not exist"));
  }
  const std::string tmp = absl::StrCat(path, ".tmp-", ::getpid());
  absl::Status written;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return absl::PermissionDeniedError(
          absl::StrCat("cannot write '", path, "': ", std::strerror(errno)));
    }
    written = write(out);
    out.flush();
    if (written.ok() && !out) {
      written = absl::DataLossError(absl::StrCat("writing '", path, "' failed"));
    }
  }
  if (!written.ok()) {
    std::remove(tmp.c_str());
    return written;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    return absl::PermissionDeniedError(
        absl::StrCat("cannot write '", path, "': ", std::strerror(err)));
  }
  return absl::OkStatus();
}

absl::Status WriteFileBytes(const std::string& path, std::string_view bytes) {
  return WriteFileAtomically(path, [bytes](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return absl::OkStatus();
  });
}

bool StdoutIsTty() { return ::isatty(STDOUT_FILENO) == 1; }
bool StderrIsTty() { return ::isatty(STDERR_FILENO) == 1; }

std::string FormatUnixMs(int64_t unix_ms) {
  if (unix_ms == 0) return "-";
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%d %H:%M:%SZ", &tm);
  return buffer;
}

std::vector<std::string> TableLines(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> widths;
  for (const auto& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  std::vector<std::string> lines;
  for (const auto& row : rows) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      line += row[i];
      if (i + 1 < row.size()) line += std::string(widths[i] - row[i].size() + 2, ' ');
    }
    lines.push_back(line);
  }
  return lines;
}

void AddSubmapCommand(CLI::App& app, const std::string& name, const std::string& help,
                      const GlobalOptions& globals, CommandOutcome& outcome, SubmapCommandRun run) {
  auto submap_id = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(name, help);
  cmd->add_option("SUBMAP", *submap_id, "Submap id")->required();
  cmd->callback([&globals, &outcome, submap_id, run = std::move(run)] {
    outcome.exit_code = run(globals, *submap_id);
  });
}

}  // namespace atlas::client
