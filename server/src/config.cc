#include "atlas/server/config.h"

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cmath>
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
    } else if (key == "shutdown_grace_seconds") {
      auto seconds = ScalarAs<double>(value, key, "a number of seconds");
      if (!seconds.ok()) return seconds.status();
      config.shutdown_grace_seconds = *seconds;
    } else {
      return BadKey(key,
                    "unknown key (known: listen, db, workers, queue_capacity, "
                    "max_upload_bytes, cache_bytes, region_max_voxels, region_max_reply_bytes, "
                    "max_concurrent_uploads, max_watchers, log_level, shutdown_grace_seconds)");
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

absl::Status ValidateConfig(const ServerConfig& config) {
  if (auto host_port = ParseHostPort(config.listen); !host_port.ok()) {
    return BadKey("listen", std::string(host_port.status().message()));
  }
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
