#include "atlas/server/config.h"

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"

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

absl::StatusOr<uint64_t> NonNegativeInteger(const YAML::Node& node, const std::string& key) {
  auto value = ScalarAs<long long>(node, key, "a non-negative integer");
  if (!value.ok()) return value.status();
  if (*value < 0) return BadKey(key, "must not be negative");
  return static_cast<uint64_t>(*value);
}

absl::StatusOr<int> SmallInteger(const YAML::Node& node, const std::string& key) {
  auto value = ScalarAs<long long>(node, key, "an integer");
  if (!value.ok()) return value.status();
  if (*value < std::numeric_limits<int>::min() || *value > std::numeric_limits<int>::max()) {
    return BadKey(key, "out of range");
  }
  return static_cast<int>(*value);
}

// The keys holding byte sizes and counts (non-negative integers), by name.
const std::map<std::string, uint64_t ServerConfig::*>& CountKeys() {
  static const std::map<std::string, uint64_t ServerConfig::*> keys = {
      {"max_upload_bytes", &ServerConfig::max_upload_bytes},
      {"cache_bytes", &ServerConfig::cache_bytes},
      {"region_max_voxels", &ServerConfig::region_max_voxels},
      {"region_max_reply_bytes", &ServerConfig::region_max_reply_bytes},
      {"max_concurrent_uploads", &ServerConfig::max_concurrent_uploads},
      {"max_watchers", &ServerConfig::max_watchers},
  };
  return keys;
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

const std::set<std::string>& LogLevels() {
  static const std::set<std::string> levels = {"trace", "debug",    "info", "warn",
                                               "error", "critical", "off"};
  return levels;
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
  for (const auto& entry : root) {
    std::string key;
    try {
      key = entry.first.as<std::string>();
    } catch (const YAML::Exception&) {
      return absl::InvalidArgumentError("config has a key that is not a string");
    }
    const YAML::Node& value = entry.second;
    if (key == "listen" || key == "db" || key == "log_level") {
      auto text = ScalarAs<std::string>(value, key, "a string");
      if (!text.ok()) return text.status();
      if (key == "listen") config.listen = *text;
      if (key == "db") config.db = *text;
      if (key == "log_level") config.log_level = *text;
    } else if (key == "workers" || key == "queue_capacity") {
      auto number = SmallInteger(value, key);
      if (!number.ok()) return number.status();
      (key == "workers" ? config.workers : config.queue_capacity) = *number;
    } else if (auto count = CountKeys().find(key); count != CountKeys().end()) {
      auto number = NonNegativeInteger(value, key);
      if (!number.ok()) return number.status();
      config.*(count->second) = *number;
    } else if (key == "auth") {
      auto on = ScalarAs<bool>(value, key, "on or off");
      if (!on.ok()) return on.status();
      config.auth = *on;
    } else if (key == "tokens") {
      auto tokens = ParseTokens(value);
      if (!tokens.ok()) return tokens.status();
      config.tokens = std::move(*tokens);
    } else if (key == "tls") {
      auto tls = ParseTls(value);
      if (!tls.ok()) return tls.status();
      config.tls = std::move(*tls);
    } else if (key == "shutdown_grace_seconds") {
      auto seconds = ScalarAs<double>(value, key, "a number of seconds");
      if (!seconds.ok()) return seconds.status();
      config.shutdown_grace_seconds = *seconds;
    } else {
      return BadKey(key,
                    "unknown key (known: listen, db, workers, queue_capacity, "
                    "max_upload_bytes, cache_bytes, region_max_voxels, region_max_reply_bytes, "
                    "max_concurrent_uploads, max_watchers, log_level, shutdown_grace_seconds, "
                    "auth, tokens, tls)");
    }
  }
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
  auto host_port = ParseHostPort(config.listen);
  if (!host_port.ok()) return BadKey("listen", std::string(host_port.status().message()));
  if (auto status = ValidateSecurity(config, host_port->host); !status.ok()) return status;
  if (config.db.empty()) return BadKey("db", "must not be empty");
  if (config.workers < 0) return BadKey("workers", "must be >= 0 (0 = number of cores)");
  if (config.workers > 1024) return BadKey("workers", "must be <= 1024");
  if (config.queue_capacity < 1) return BadKey("queue_capacity", "must be >= 1");
  if (config.max_upload_bytes < 1) return BadKey("max_upload_bytes", "must be >= 1");
  if (config.region_max_voxels < 1) return BadKey("region_max_voxels", "must be >= 1");
  if (config.region_max_reply_bytes < 1) return BadKey("region_max_reply_bytes", "must be >= 1");
  for (const auto& [key, value] :
       {std::pair<const char*, uint64_t>{"max_concurrent_uploads", config.max_concurrent_uploads},
        {"max_watchers", config.max_watchers}}) {
    if (value < 1 || value > 100000) return BadKey(key, "must be between 1 and 100000");
  }
  if (LogLevels().count(config.log_level) == 0) {
    return BadKey("log_level", absl::StrCat("'", config.log_level,
                                            "' is not one of trace, debug, info, warn, error, "
                                            "critical, off"));
  }
  if (!std::isfinite(config.shutdown_grace_seconds) || config.shutdown_grace_seconds < 0) {
    return BadKey("shutdown_grace_seconds", "must be a finite number >= 0");
  }
  return absl::OkStatus();
}

int EffectiveWorkers(const ServerConfig& config) {
  if (config.workers > 0) return config.workers;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

CommandLine ParseCommandLine(int argc, const char* const* argv) {
  CommandLine result;
  CLI::App app{"atlasd: the octoatlas map server (multi-robot OctoMap atlas over gRPC)", "atlasd"};
  std::string config_file, db, listen, log_level;
  int workers = 0, queue_capacity = 0;
  uint64_t max_upload_bytes = 0, cache_bytes = 0;
  app.set_version_flag("--version", std::string("atlasd ") + ATLAS_VERSION);
  auto* config_opt = app.add_option("--config", config_file, "YAML config file");
  auto* db_opt = app.add_option("--db", db, "SQLite database file (default ./var/atlas.db)");
  auto* listen_opt =
      app.add_option("--listen", listen, "HOST:PORT to listen on (default 127.0.0.1:50051)");
  auto* workers_opt = app.add_option("--workers", workers, "worker threads (0 = cores)");
  auto* queue_opt = app.add_option("--queue-capacity", queue_capacity, "max queued jobs");
  auto* upload_opt = app.add_option("--max-upload-bytes", max_upload_bytes, "upload size limit");
  auto* cache_opt = app.add_option("--cache-bytes", cache_bytes, "decoded-octree cache size");
  auto* level_opt = app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.add_option("--port-file", result.port_file, "write the bound HOST:PORT to this file");
  (void)config_opt;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::ostringstream out, err;
    result.exit_code = app.exit(e, out, err);
    result.exit_message = out.str() + err.str();
    return result;
  }

  ServerConfig config;
  if (!config_file.empty()) {
    std::ifstream in(config_file);
    if (!in) {
      result.exit_code = 2;
      result.exit_message = "atlasd: cannot read config file " + config_file + "\n";
      return result;
    }
    std::stringstream text;
    text << in.rdbuf();
    auto parsed = ParseConfigYaml(text.str(), config);
    if (!parsed.ok()) {
      result.exit_code = 2;
      result.exit_message =
          absl::StrCat("atlasd: ", config_file, ": ", parsed.status().message(), "\n");
      return result;
    }
    config = *parsed;
  }
  if (db_opt->count() > 0) config.db = db;
  if (listen_opt->count() > 0) config.listen = listen;
  if (workers_opt->count() > 0) config.workers = workers;
  if (queue_opt->count() > 0) config.queue_capacity = queue_capacity;
  if (upload_opt->count() > 0) config.max_upload_bytes = max_upload_bytes;
  if (cache_opt->count() > 0) config.cache_bytes = cache_bytes;
  if (level_opt->count() > 0) config.log_level = log_level;
  if (auto status = ValidateConfig(config); !status.ok()) {
    result.exit_code = 2;
    result.exit_message = absl::StrCat("atlasd: invalid configuration: ", status.message(), "\n");
    return result;
  }
  result.config = config;
  return result;
}

}  // namespace atlas::server
