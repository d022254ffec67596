#include "atlas/server/config.h"

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>
#include <type_traits>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "atlas/alignment/aligner.h"
#include "atlas/storage/atlas_db.h"

namespace atlas::server {
namespace {

absl::Status BadKey(const std::string& key, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat("config key '", key, "': ", why));
}

// yaml-cpp reports conversion failures by exception; they stay inside this file.
template <typename T>
absl::StatusOr<T> ScalarAs(const YAML::Node& node, const std::string& key, const char* type_name) {
  if (!node.IsScalar()) return BadKey(key, absl::StrCat("expected ", type_name));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    return BadKey(key, absl::StrCat("expected ", type_name, ", got '", node.Scalar(), "'"));
  }
}

// Where one key's value lives in the config.
using FieldRef = std::variant<std::string*, int*, uint64_t*, double*>;

// One configuration key: its YAML name ("section.key" inside a section), its command-line flag,
// the help text, where its value lives and, for numbers, the inclusive range it must lie in.
// This table drives the YAML parser, the flags and the range checks.
struct KeySpec {
  const char* name;
  const char* flag;
  const char* help;
  FieldRef (*field)(ServerConfig&);
  double min = 0.0;
  double max = std::numeric_limits<double>::infinity();
};

constexpr double kNoLimit = std::numeric_limits<double>::infinity();

const std::vector<KeySpec>& Keys() {
  static const std::vector<KeySpec> keys = {
      {"listen", "--listen", "HOST:PORT to listen on (port 0 = any free port)",
       [](ServerConfig& c) -> FieldRef { return &c.listen; }},
      {"db", "--db",
       "SQLite database file, or a PostgreSQL database as postgresql://USER@HOST:PORT/DBNAME "
       "(password from PGPASSWORD or ~/.pgpass, never in the URL)",
       [](ServerConfig& c) -> FieldRef { return &c.db; }},
      {"workers", "--workers", "worker threads (0 = as many as the cores hold)",
       [](ServerConfig& c) -> FieldRef { return &c.workers; }, 0, 1024},
      {"queue_capacity", "--queue-capacity", "jobs queued or running at once",
       [](ServerConfig& c) -> FieldRef { return &c.queue_capacity; }, 1, 1e9},
      {"max_upload_bytes", "--max-upload-bytes", "largest accepted octree upload, bytes",
       [](ServerConfig& c) -> FieldRef { return &c.max_upload_bytes; }, 1, kNoLimit},
      {"max_total_bytes", "--max-total-bytes",
       "stored octree bytes (every version) at most; an upload beyond is refused (0 = no cap)",
       [](ServerConfig& c) -> FieldRef { return &c.max_total_bytes; }, 0, kNoLimit},
      {"cache_bytes", "--cache-bytes", "decoded-octree cache, bytes (0 = none)",
       [](ServerConfig& c) -> FieldRef { return &c.cache_bytes; }, 0, kNoLimit},
      {"region_max_voxels", "--region-max-voxels",
       "region queries estimated to build more voxels are refused",
       [](ServerConfig& c) -> FieldRef { return &c.region_max_voxels; }, 1, kNoLimit},
      {"region_max_reply_bytes", "--region-max-reply-bytes",
       "region queries estimated to reply with more bytes are refused",
       [](ServerConfig& c) -> FieldRef { return &c.region_max_reply_bytes; }, 1, kNoLimit},
      {"region_max_grid_cells", "--region-max-grid-cells",
       "2D grid queries with more cells are refused",
       [](ServerConfig& c) -> FieldRef { return &c.region_max_grid_cells; }, 1, kNoLimit},
      {"max_concurrent_uploads", "--max-concurrent-uploads", "upload streams open at once",
       [](ServerConfig& c) -> FieldRef { return &c.max_concurrent_uploads; }, 1, 100000},
      {"max_watchers", "--max-watchers", "WatchJobs streams open at once",
       [](ServerConfig& c) -> FieldRef { return &c.max_watchers; }, 1, 100000},
      {"log_level", "--log-level", "trace, debug, info, warn, error, critical, off",
       [](ServerConfig& c) -> FieldRef { return &c.log_level; }},
      {"shutdown_grace_seconds", "--shutdown-grace-seconds",
       "on SIGINT/SIGTERM, seconds running jobs get before they are cancelled and re-queued",
       [](ServerConfig& c) -> FieldRef { return &c.shutdown_grace_seconds; }, 0, 86400},
      {"job_lease_seconds", "--job-lease-seconds",
       "PostgreSQL nodes: seconds a job stays leased to its node without renewal",
       [](ServerConfig& c) -> FieldRef { return &c.job_lease_seconds; }, 0.2, 86400},
      {"job_lease_renew_seconds", "--job-lease-renew-seconds",
       "PostgreSQL nodes: seconds between lease renewals (below job_lease_seconds)",
       [](ServerConfig& c) -> FieldRef { return &c.job_lease_renew_seconds; }, 0.05, 86400},
      {"job_share_after_seconds", "--job-share-after-seconds",
       "PostgreSQL nodes: seconds a job waits queued on a busy node before an idle node takes it "
       "(0 = never)",
       [](ServerConfig& c) -> FieldRef { return &c.job_share_after_seconds; }, 0, 86400},
      {"cores", "--cores", "cores atlasd may use (0 = all of the machine's)",
       [](ServerConfig& c) -> FieldRef { return &c.cores; }, 0, 4096},
      {"align.method", "--align-method", "alignment method of the worker pool",
       [](ServerConfig& c) -> FieldRef { return &c.align.method; }},
      {"align.params_file", "--align-params-file", "JSON file of aligner parameters",
       [](ServerConfig& c) -> FieldRef { return &c.align.params_file; }},
      {"align.time_budget_seconds", "--align-time-budget-seconds",
       "wall clock of one alignment job, seconds",
       [](ServerConfig& c) -> FieldRef { return &c.align.time_budget_seconds; }, 0.1, 86400},
      {"align.pair_time_budget_seconds", "--align-pair-time-budget-seconds",
       "wall clock of one pair's alignment, seconds",
       [](ServerConfig& c) -> FieldRef { return &c.align.pair_time_budget_seconds; }, 0.1, 3600},
      {"align.max_candidates", "--align-max-candidates",
       "stored submaps one upload is aligned against",
       [](ServerConfig& c) -> FieldRef { return &c.align.max_candidates; }, 1, 100000},
      {"align.threads_per_alignment", "--align-threads", "threads of one alignment",
       [](ServerConfig& c) -> FieldRef { return &c.align.threads_per_alignment; }, 1, 256},
      {"align.prepared_cache_bytes", "--align-prepared-cache-bytes",
       "prepared-map cache, bytes (0 = none)",
       [](ServerConfig& c) -> FieldRef { return &c.align.prepared_cache_bytes; }, 0, kNoLimit},
      {"graph.suspect_rotation_deg", "--graph-suspect-rotation-deg",
       "an edge disagreeing with the optimised poses by more degrees is suspect",
       [](ServerConfig& c) -> FieldRef { return &c.graph.suspect_rotation_deg; }, 0.01, 180},
      {"graph.suspect_translation_m", "--graph-suspect-translation-m",
       "... or by more metres (at least graph.suspect_translation_voxels voxels)",
       [](ServerConfig& c) -> FieldRef { return &c.graph.suspect_translation_m; }, 0.001, 1e6},
      {"graph.suspect_translation_voxels", "--graph-suspect-translation-voxels",
       "the translation bound in voxels of the coarser map of the edge",
       [](ServerConfig& c) -> FieldRef { return &c.graph.suspect_translation_voxels; }, 0, 1e6},
      {"graph.max_suspects", "--graph-max-suspects",
       "edges left out as suspect per component and optimisation, at most",
       [](ServerConfig& c) -> FieldRef { return &c.graph.max_suspects; }, 0, 100000},
      {"graph.max_iterations", "--graph-max-iterations",
       "solver iterations of one pose-graph optimisation",
       [](ServerConfig& c) -> FieldRef { return &c.graph.max_iterations; }, 1, 100000},
  };
  return keys;
}

const KeySpec* FindKey(const std::string& name) {
  for (const KeySpec& spec : Keys()) {
    if (name == spec.name) return &spec;
  }
  return nullptr;
}

bool IsSection(const std::string& name) {
  const std::string prefix = name + ".";
  for (const KeySpec& spec : Keys()) {
    if (std::string_view(spec.name).substr(0, prefix.size()) == prefix) return true;
  }
  return false;
}

std::string KnownKeys() {
  std::vector<std::string> names;
  for (const KeySpec& spec : Keys()) names.emplace_back(spec.name);
  for (const char* name : {"auth", "tokens", "tls"}) names.emplace_back(name);
  return absl::StrJoin(names, ", ");
}

// Reads a scalar into the key's field; the range is checked by ValidateConfig.
absl::Status AssignScalar(const KeySpec& spec, const YAML::Node& node, ServerConfig& config) {
  const std::string key = spec.name;
  return std::visit(
      [&](auto* field) -> absl::Status {
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, std::string>) {
          auto text = ScalarAs<std::string>(node, key, "a string");
          if (!text.ok()) return text.status();
          *field = *text;
        } else if constexpr (std::is_same_v<T, double>) {
          auto number = ScalarAs<double>(node, key, "a number");
          if (!number.ok()) return number.status();
          *field = *number;
        } else {
          auto number = ScalarAs<long long>(node, key, "an integer");
          if (!number.ok()) return number.status();
          if (std::is_unsigned_v<T> && *number < 0) return BadKey(key, "must not be negative");
          if (static_cast<double>(*number) < static_cast<double>(std::numeric_limits<T>::min()) ||
              static_cast<double>(*number) > static_cast<double>(std::numeric_limits<T>::max())) {
            return BadKey(key, "out of range");
          }
          *field = static_cast<T>(*number);
        }
        return absl::OkStatus();
      },
      spec.field(config));
}

// A mapping of string fields, each stored through `fields`; an unknown field is refused.
absl::Status ParseStringFields(const YAML::Node& node, const std::string& key,
                               const std::map<std::string, std::string*>& fields) {
  if (!node.IsMap()) return BadKey(key, "expected a mapping");
  for (const auto& entry : node) {
    const std::string field = entry.first.Scalar();
    const auto target = fields.find(field);
    if (target == fields.end()) {
      std::string known;
      for (const auto& [name, unused] : fields) known += (known.empty() ? "" : ", ") + name;
      return BadKey(key, absl::StrCat("unknown field '", field, "' (known: ", known, ")"));
    }
    auto text = ScalarAs<std::string>(entry.second, absl::StrCat(key, ".", field), "a string");
    if (!text.ok()) return text.status();
    *target->second = *text;
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<TokenEntry>> ParseTokens(const YAML::Node& node) {
  std::vector<TokenEntry> tokens;
  if (node.IsNull()) return tokens;
  if (!node.IsSequence()) return BadKey("tokens", "expected a list of {name, role, sha256, ...}");
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string key = absl::StrCat("tokens[", i, "]");
    TokenEntry token;
    std::string role = "robot";
    if (auto status = ParseStringFields(node[i], key,
                                        {{"name", &token.name},
                                         {"role", &role},
                                         {"robot_id", &token.robot_id},
                                         {"sha256", &token.sha256_hex}});
        !status.ok()) {
      return status;
    }
    const std::optional<Role> parsed_role = RoleFromName(role);
    if (!parsed_role) {
      return BadKey(key + ".role", absl::StrCat("'", role, "' is not robot or admin"));
    }
    token.role = *parsed_role;
    tokens.push_back(std::move(token));
  }
  return tokens;
}

absl::StatusOr<TlsConfig> ParseTls(const YAML::Node& node) {
  TlsConfig tls;
  if (node.IsNull()) return tls;
  if (auto status = ParseStringFields(node, "tls",
                                      {{"cert_file", &tls.cert_file},
                                       {"key_file", &tls.key_file},
                                       {"client_ca_file", &tls.client_ca_file}});
      !status.ok()) {
    return status;
  }
  return tls;
}

// Who may connect: beyond loopback only authenticated callers over TLS.
absl::Status ValidateSecurity(const ServerConfig& config, const std::string& host) {
  if (auto status = ValidateTokens(config.tokens); !status.ok()) return status;
  if (config.auth && config.tokens.empty()) {
    return BadKey("tokens", "auth is on but no token is configured (atlasctl token new makes one)");
  }
  const TlsConfig& tls = config.tls;
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    return BadKey("tls", "cert_file and key_file go together");
  }
  if (tls.requires_client_certificates() && !tls.enabled()) {
    return BadKey("tls.client_ca_file", "client certificates need the server's cert_file too");
  }
  if (IsLoopbackHost(host)) return absl::OkStatus();
  if (!config.auth) {
    return BadKey("auth", absl::StrCat("listen address ", config.listen,
                                       " is not loopback, and with auth off anyone who reaches "
                                       "it could change the atlas; set auth: on with tokens "
                                       "(and tls), or listen on 127.0.0.1"));
  }
  if (!tls.enabled()) {
    return BadKey("tls", absl::StrCat("listen address ", config.listen,
                                      " is not loopback, and without TLS tokens and maps would "
                                      "cross the network in clear; set tls.cert_file and "
                                      "tls.key_file, or listen on 127.0.0.1"));
  }
  return absl::OkStatus();
}

absl::Status ReadPemFile(const std::string& key, const std::string& path, std::string* pem) {
  if (path.empty() || !pem->empty()) return absl::OkStatus();
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in || text.str().empty()) {
    return absl::NotFoundError(absl::StrCat("config key '", key, "': cannot read ", path));
  }
  *pem = text.str();
  return absl::OkStatus();
}

// The keys whose values are not scalars of the table (a switch, a list, a mapping): handled
// here, or nullopt when `key` is not one of them.
std::optional<absl::Status> ParseSecurityKey(const std::string& key, const YAML::Node& value,
                                             ServerConfig& config) {
  if (key == "auth") {
    auto on = ScalarAs<bool>(value, key, "on or off");
    if (on.ok()) config.auth = *on;
    return on.status();
  }
  if (key == "tokens") {
    auto tokens = ParseTokens(value);
    if (tokens.ok()) config.tokens = std::move(*tokens);
    return tokens.status();
  }
  if (key == "tls") {
    auto tls = ParseTls(value);
    if (tls.ok()) config.tls = std::move(*tls);
    return tls.status();
  }
  return std::nullopt;
}

absl::Status ParseMapping(const YAML::Node& mapping, const std::string& prefix,
                          ServerConfig& config) {
  for (const auto& entry : mapping) {
    std::string key;
    try {
      key = prefix + entry.first.as<std::string>();
    } catch (const YAML::Exception&) {
      return absl::InvalidArgumentError("config has a key that is not a string");
    }
    const YAML::Node& value = entry.second;
    if (const KeySpec* spec = FindKey(key)) {
      if (auto status = AssignScalar(*spec, value, config); !status.ok()) return status;
    } else if (auto status = ParseSecurityKey(key, value, config); status.has_value()) {
      if (!status->ok()) return *status;
    } else if (IsSection(key)) {
      if (!value.IsMap()) return BadKey(key, "expected a mapping of keys");
      if (auto status = ParseMapping(value, key + ".", config); !status.ok()) return status;
    } else {
      return BadKey(key, absl::StrCat("unknown key (known: ", KnownKeys(), ")"));
    }
  }
  return absl::OkStatus();
}

// The key's number as a double, or nullopt for a string key.
std::optional<double> NumberOf(const KeySpec& spec, ServerConfig& config) {
  return std::visit(
      [](auto* field) -> std::optional<double> {
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return std::nullopt;
        } else {
          return static_cast<double>(*field);
        }
      },
      spec.field(config));
}

absl::Status CheckRanges(ServerConfig config) {
  for (const KeySpec& spec : Keys()) {
    const std::optional<double> number = NumberOf(spec, config);
    if (!number) continue;
    if (!std::isfinite(*number) || *number < spec.min || *number > spec.max) {
      return BadKey(spec.name, spec.max == kNoLimit
                                   ? absl::StrCat("must be a number >= ", spec.min)
                                   : absl::StrCat("must be in [", spec.min, ", ", spec.max, "]"));
    }
  }
  return absl::OkStatus();
}

const std::set<std::string>& LogLevels() {
  static const std::set<std::string> levels = {"trace", "debug",    "info", "warn",
                                               "error", "critical", "off"};
  return levels;
}

absl::Status CheckAlignSection(const ServerConfig& config) {
  const std::vector<std::string> methods = alignment::Aligner::MethodNames();
  if (std::find(methods.begin(), methods.end(), config.align.method) == methods.end()) {
    return BadKey("align.method", absl::StrCat("'", config.align.method, "' is not one of ",
                                               absl::StrJoin(methods, ", ")));
  }
  const int cores = EffectiveCores(config);
  if (config.align.threads_per_alignment > cores) {
    return BadKey("align.threads_per_alignment",
                  absl::StrCat(config.align.threads_per_alignment, " exceeds the ", cores,
                               " cores given (key 'cores')"));
  }
  if (config.workers > 0 &&
      static_cast<int64_t>(config.workers) * config.align.threads_per_alignment > cores) {
    return BadKey("workers",
                  absl::StrCat(config.workers, " workers x ", config.align.threads_per_alignment,
                               " align.threads_per_alignment exceed the ", cores,
                               " cores given (key 'cores')"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<ServerConfig> ParseConfigYaml(const std::string& yaml_text,
                                             const ServerConfig& base) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("config is not valid YAML: ", e.what()));
  }
  ServerConfig config = base;
  if (root.IsNull()) return config;  // an empty file keeps the defaults
  if (!root.IsMap()) return absl::InvalidArgumentError("config must be a mapping of keys");
  if (auto status = ParseMapping(root, "", config); !status.ok()) return status;
  return config;
}

absl::StatusOr<HostPort> ParseHostPort(const std::string& address) {
  HostPort result;
  std::string port_text;
  if (!address.empty() && address.front() == '[') {
    const size_t close = address.find(']');
    if (close == std::string::npos || close + 1 >= address.size() || address[close + 1] != ':') {
      return absl::InvalidArgumentError(absl::StrCat("'", address, "' is not [HOST]:PORT"));
    }
    result.host = address.substr(0, close + 1);
    port_text = address.substr(close + 2);
  } else {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos || colon == 0 || address.find(':') != colon) {
      return absl::InvalidArgumentError(absl::StrCat("'", address, "' is not HOST:PORT"));
    }
    result.host = address.substr(0, colon);
    port_text = address.substr(colon + 1);
  }
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("'", address, "' has no valid port"));
  }
  result.port = std::stoi(port_text);
  if (result.port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("'", address, "': port above 65535"));
  }
  return result;
}

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost" || host == "[::1]") return true;
  // 127.0.0.0/8 written as a dotted quad.
  int parts[4];
  char tail = 0;
  if (std::sscanf(host.c_str(), "%d.%d.%d.%d%c", &parts[0], &parts[1], &parts[2], &parts[3],
                  &tail) != 4) {
    return false;
  }
  for (int part : parts) {
    if (part < 0 || part > 255) return false;
  }
  return parts[0] == 127;
}

absl::Status LoadTlsFiles(TlsConfig* tls) {
  if (auto status = ReadPemFile("tls.cert_file", tls->cert_file, &tls->cert_pem); !status.ok()) {
    return status;
  }
  if (auto status = ReadPemFile("tls.key_file", tls->key_file, &tls->key_pem); !status.ok()) {
    return status;
  }
  return ReadPemFile("tls.client_ca_file", tls->client_ca_file, &tls->client_ca_pem);
}

absl::Status ValidateConfig(const ServerConfig& config) {
  if (auto status = CheckRanges(config); !status.ok()) return status;
  auto host_port = ParseHostPort(config.listen);
  if (!host_port.ok()) return BadKey("listen", std::string(host_port.status().message()));
  if (auto status = ValidateSecurity(config, host_port->host); !status.ok()) return status;
  if (config.db.empty()) return BadKey("db", "must not be empty");
  if (auto status = storage::AtlasDb::CheckPath(config.db); !status.ok()) {
    return BadKey("db", std::string(status.message()));
  }
  if (config.job_lease_renew_seconds >= config.job_lease_seconds) {
    return BadKey("job_lease_renew_seconds",
                  absl::StrCat("must be below job_lease_seconds (", config.job_lease_seconds,
                               "), or leases run out between renewals"));
  }
  if (LogLevels().count(config.log_level) == 0) {
    return BadKey("log_level", absl::StrCat("'", config.log_level,
                                            "' is not one of trace, debug, info, warn, error, "
                                            "critical, off"));
  }
  return CheckAlignSection(config);
}

int EffectiveCores(const ServerConfig& config) {
  if (config.cores > 0) return config.cores;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

int EffectiveWorkers(const ServerConfig& config) {
  if (config.workers > 0) return config.workers;
  return std::max(1, EffectiveCores(config) / std::max(1, config.align.threads_per_alignment));
}

namespace {

// Reads --config FILE over the defaults; exit_code is set on failure.
void ReadConfigFile(const std::string& path, CommandLine& result) {
  std::ifstream in(path);
  if (!in) {
    result.exit_code = 2;
    result.exit_message = "atlasd: cannot read config file " + path + "\n";
    return;
  }
  std::stringstream text;
  text << in.rdbuf();
  auto parsed = ParseConfigYaml(text.str(), result.config);
  if (!parsed.ok()) {
    result.exit_code = 2;
    result.exit_message = absl::StrCat("atlasd: ", path, ": ", parsed.status().message(), "\n");
    return;
  }
  result.config = *parsed;
}

}  // namespace

CommandLine ParseCommandLine(int argc, const char* const* argv) {
  CommandLine result;
  CLI::App app{"atlasd: the octoatlas map server (multi-robot OctoMap atlas over gRPC)", "atlasd"};
  std::string config_file;
  app.set_version_flag("--version", std::string("atlasd ") + ATLAS_VERSION);
  app.add_option("--config", config_file, "YAML config file");
  app.add_option("--port-file", result.port_file, "write the bound HOST:PORT to this file");
  // Flag values are taken as text and read like the file's scalars, so both give the same errors.
  std::vector<std::string> flag_values(Keys().size());
  std::vector<CLI::Option*> flag_options(Keys().size(), nullptr);
  for (size_t i = 0; i < Keys().size(); ++i) {
    flag_options[i] = app.add_option(Keys()[i].flag, flag_values[i],
                                     absl::StrCat(Keys()[i].help, " (key ", Keys()[i].name, ")"));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    result.exit_code = app.exit(e, out, err);
    result.exit_message = out.str() + err.str();
    return result;
  }

  if (!config_file.empty()) ReadConfigFile(config_file, result);
  if (result.exit_code) return result;
  absl::Status status = absl::OkStatus();
  for (size_t i = 0; i < Keys().size() && status.ok(); ++i) {
    if (flag_options[i]->count() == 0) continue;
    status = AssignScalar(Keys()[i], YAML::Node(flag_values[i]), result.config);
  }
  if (status.ok()) status = ValidateConfig(result.config);
  if (!status.ok()) {
    result.exit_code = 2;
    result.exit_message = absl::StrCat("atlasd: invalid configuration: ", status.message(), "\n");
  }
  return result;
}

namespace {

// Sets every leaf of a JSON object as a dotted aligner parameter ("yaw.verify.margin").
absl::Status ApplyJsonParams(const nlohmann::json& object, const std::string& prefix,
                             alignment::AlignerParams& params) {
  for (const auto& [name, value] : object.items()) {
    const std::string key = prefix + name;
    absl::Status status;
    if (value.is_object()) {
      status = ApplyJsonParams(value, key + ".", params);
    } else if (value.is_boolean()) {
      status = alignment::SetAlignerParam(params, key, value.get<bool>() ? 1.0 : 0.0);
    } else if (value.is_number()) {
      status = alignment::SetAlignerParam(params, key, value.get<double>());
    } else if (value.is_string()) {
      status = alignment::SetAlignerParam(params, key, value.get<std::string>());
    } else {
      status = absl::InvalidArgumentError(
          absl::StrCat("'", key, "' is not a number, bool, string or object"));
    }
    if (!status.ok()) return status;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<alignment::AlignerParams> AlignerParamsFromConfig(const AlignConfig& align) {
  alignment::AlignerParams params;
  if (!align.params_file.empty()) {
    std::ifstream in(align.params_file);
    if (!in) return BadKey("align.params_file", absl::StrCat("cannot read ", align.params_file));
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::json root = nlohmann::json::parse(text.str(), /*cb=*/nullptr,
                                                      /*allow_exceptions=*/false);
    if (root.is_discarded() || !root.is_object()) {
      return BadKey("align.params_file", absl::StrCat(align.params_file, " is not a JSON object"));
    }
    if (auto status = ApplyJsonParams(root, "", params); !status.ok()) {
      return BadKey("align.params_file", absl::StrCat(align.params_file, ": ", status.message()));
    }
  }
  params.method = align.method;
  params.time_budget_seconds = align.pair_time_budget_seconds;
  params.threads = align.threads_per_alignment;
  return params;
}

}  // namespace atlas::server
