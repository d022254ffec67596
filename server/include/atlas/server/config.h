// atlasd configuration: defaults, a YAML config file, and command-line flags (flags win over the
// file, the file over the defaults). Validated once, at start-up; an invalid value is refused
// with a message naming its key.
//
// Thread safety: value types and free functions; thread-compatible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/aligner_params.h"
#include "atlas/server/access_policy.h"
#include "atlas/server/pose_graph_optimizer.h"

namespace atlas::server {

// The `align:` section: how the worker pool aligns each upload.
struct AlignConfig {
  std::string method = "default";  // one of alignment::Aligner::MethodNames()
  std::string params_file;  // JSON of aligner parameters (nested objects = dotted keys); "" = none
  double time_budget_seconds = 300.0;            // wall clock of one job (every pair together), s
  double pair_time_budget_seconds = 30.0;        // wall clock of one Align()/Refine() call, s
  int max_candidates = 8;                        // stored submaps one upload is aligned against
  int threads_per_alignment = 1;                 // threads of one Align()/Refine() call
  uint64_t prepared_cache_bytes = 512ull << 20;  // prepared-map cache capacity, bytes
};

// TLS of the listening port. The server reads the files at start-up (LoadTlsFiles) unless the
// PEM text is set already.
struct TlsConfig {
  std::string cert_file;       // server certificate chain, PEM; empty (and no cert_pem) = no TLS
  std::string key_file;        // the certificate's private key, PEM
  std::string client_ca_file;  // CA, PEM, that client certificates must chain to; empty = no mTLS
  std::string cert_pem;        // contents of cert_file
  std::string key_pem;         // contents of key_file
  std::string client_ca_pem;   // contents of client_ca_file
  bool enabled() const { return !cert_file.empty() || !cert_pem.empty(); }
  bool requires_client_certificates() const {
    return !client_ca_file.empty() || !client_ca_pem.empty();
  }
};

struct ServerConfig {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 = any free port
  // SQLite database file, or a PostgreSQL URL postgresql://USER@HOST:PORT/DBNAME (several
  // atlasd may share one PostgreSQL database).
  std::string db = "./var/atlas.db";
  int workers = 0;           // alignment worker threads; 0 = number of cores
  int queue_capacity = 256;  // jobs queued or running at once (beyond: RESOURCE_EXHAUSTED)
  uint64_t max_upload_bytes = 512ull << 20;  // largest accepted octree upload, bytes
  uint64_t cache_bytes = 1ull << 30;         // decoded-octree cache capacity, bytes; 0 = no cache
  // Stored octree bytes (every version of every submap) after an upload, at most; beyond it the
  // upload is refused with RESOURCE_EXHAUSTED. 0 = no cap.
  uint64_t max_total_bytes = 0;
  // A region query estimated (from the stored bounding boxes) to build more voxels or a larger
  // reply than these is refused with RESOURCE_EXHAUSTED before any work.
  uint64_t region_max_voxels = 40'000'000;         // voxels at the region resolution
  uint64_t region_max_reply_bytes = 256ull << 20;  // encoded region octree or grid, bytes
  uint64_t region_max_grid_cells = 25'000'000;     // cells of one 2D grid query
  uint64_t max_concurrent_uploads = 64;  // upload streams open at once (beyond: RESOURCE_EXHAUSTED)
  uint64_t max_watchers = 256;     // WatchJobs streams open at once (beyond: RESOURCE_EXHAUSTED)
  std::string log_level = "info";  // trace, debug, info, warn, error, critical, off
  double shutdown_grace_seconds = 10.0;  // SIGINT/SIGTERM: time for running jobs to finish, s
  // Several nodes on one PostgreSQL atlas: a job is leased to the node running it for this
  // long, renewed every job_lease_renew_seconds; a node that dies loses its jobs to the other
  // nodes once their leases run out. Unused on SQLite.
  double job_lease_seconds = 30.0;       // s
  double job_lease_renew_seconds = 5.0;  // s, below job_lease_seconds
  // A job queued this long on a busy node is taken by a node with an idle worker; 0: each node
  // runs only the jobs of its own uploads (and those of dead nodes).
  double job_share_after_seconds = 2.0;  // s
  int cores = 0;  // cores atlasd may use (workers x align.threads_per_alignment); 0 = all
  AlignConfig align;
  PoseGraphParams graph;  // the `graph:` section: pose-graph optimisation and suspect edges
  // on: every RPC needs a bearer token from `tokens`. off is allowed on loopback addresses only.
  bool auth = false;
  std::vector<TokenEntry> tokens;  // accepted tokens (only their SHA-256 digests)
  TlsConfig tls;                   // required on any address but loopback
};

// Parses YAML text (a mapping of the keys of ServerConfig) over `base`. An unknown key, a value of
// the wrong type or YAML that does not parse gives INVALID_ARGUMENT naming the key (or the line).
absl::StatusOr<ServerConfig> ParseConfigYaml(const std::string& yaml_text,
                                             const ServerConfig& base);

// Checks every value; INVALID_ARGUMENT naming the first bad key. Listening beyond loopback is
// refused unless auth is on and TLS is configured.
absl::Status ValidateConfig(const ServerConfig& config);

// Reads the PEM files named in `tls` into those of its *_pem fields that are still empty.
// NOT_FOUND naming the key and the file that cannot be read.
absl::Status LoadTlsFiles(TlsConfig* tls);

// True for 127.0.0.0/8, ::1 and "localhost": addresses no other machine can reach.
bool IsLoopbackHost(const std::string& host);

// Splits "HOST:PORT" ("[::1]:PORT" for IPv6). INVALID_ARGUMENT when malformed.
struct HostPort {
  std::string host;
  int port = 0;
};
absl::StatusOr<HostPort> ParseHostPort(const std::string& address);

// The cores actually given: `cores`, or the machine's when 0 (at least 1).
int EffectiveCores(const ServerConfig& config);
// The worker count actually used: `workers`, or when 0 as many as the cores hold alignments of
// align.threads_per_alignment threads (at least 1). ValidateConfig refuses an explicit count
// whose threads exceed the cores.
int EffectiveWorkers(const ServerConfig& config);

// The aligner's parameters: the params file (read here) with the section's method, pair time
// budget and threads over it. INVALID_ARGUMENT naming the file and key for an unreadable file,
// bad JSON or a parameter the aligner refuses.
absl::StatusOr<alignment::AlignerParams> AlignerParamsFromConfig(const AlignConfig& align);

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
