// atlasd configuration: defaults, a YAML config file, and command-line flags (flags win over the
// file, the file over the defaults). Validated once, at start-up; an invalid value is refused
// with a message naming its key.
//
// Thread safety: value types and free functions; thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"

namespace atlas::server {

struct ServerConfig {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 = any free port
  std::string db = "./var/atlas.db";       // SQLite database file
  int workers = 0;                         // alignment worker threads; 0 = number of cores
  int queue_capacity = 256;  // jobs queued or running at once (beyond: RESOURCE_EXHAUSTED)
  uint64_t max_upload_bytes = 512ull << 20;  // largest accepted octree upload, bytes
  uint64_t cache_bytes = 1ull << 30;         // decoded-octree cache capacity, bytes; 0 = no cache
  // A region query estimated (from the stored bounding boxes) to build more voxels or a larger
  // reply than these is refused with RESOURCE_EXHAUSTED before any work.
  uint64_t region_max_voxels = 40'000'000;         // voxels at the region resolution
  uint64_t region_max_reply_bytes = 256ull << 20;  // encoded region octree, bytes
  uint64_t max_concurrent_uploads = 64;  // upload streams open at once (beyond: RESOURCE_EXHAUSTED)
  uint64_t max_watchers = 256;     // WatchJobs streams open at once (beyond: RESOURCE_EXHAUSTED)
  std::string log_level = "info";  // trace, debug, info, warn, error, critical, off
  double shutdown_grace_seconds = 10.0;  // SIGINT/SIGTERM: time for running jobs to finish, s
};

// Parses YAML text (a mapping of the keys of ServerConfig) over `base`. An unknown key, a value of
// the wrong type or YAML that does not parse gives INVALID_ARGUMENT naming the key (or the line).
absl::StatusOr<ServerConfig> ParseConfigYaml(const std::string& yaml_text,
                                             const ServerConfig& base);

// Checks every value; INVALID_ARGUMENT naming the first bad key.
absl::Status ValidateConfig(const ServerConfig& config);

// Splits "HOST:PORT" ("[::1]:PORT" for IPv6). INVALID_ARGUMENT when malformed.
struct HostPort {
  std::string host;
  int port = 0;
};
absl::StatusOr<HostPort> ParseHostPort(const std::string& address);

// The worker count actually used (0 resolved to the number of cores, at least 1).
int EffectiveWorkers(const ServerConfig& config);

// atlasd's command line, parsed (the config file is read here too: this is the one place that
// touches flags and files for configuration).
struct CommandLine {
  ServerConfig config;
  std::string port_file;  // when set, the bound HOST:PORT is written there after start-up
  // Set when the process should exit at once: --help / --version text (exit 0), or an error
  // (exit non-zero) whose message is in `exit_message`.
  std::optional<int> exit_code;
  std::string exit_message;
};
CommandLine ParseCommandLine(int argc, const char* const* argv);

}  // namespace atlas::server
