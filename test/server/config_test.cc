#include "atlas/server/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace atlas::server {
namespace {

TEST(ConfigTest, ValidYamlOverridesDefaults) {
  auto config = ParseConfigYaml(
      "listen: 127.0.0.1:6000\n"
      "db: /tmp/x.db\n"
      "workers: 3\n"
      "cores: 3\n"
      "queue_capacity: 17\n"
      "max_upload_bytes: 1000\n"
      "max_total_bytes: 25000\n"
      "cache_bytes: 0\n"
      "region_max_voxels: 1234\n"
      "region_max_reply_bytes: 5678\n"
      "max_concurrent_uploads: 3\n"
      "max_watchers: 9\n"
      "log_level: debug\n"
      "shutdown_grace_seconds: 2.5\n",
      ServerConfig{});
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->listen, "127.0.0.1:6000");
  EXPECT_EQ(config->db, "/tmp/x.db");
  EXPECT_EQ(config->workers, 3);
  EXPECT_EQ(config->queue_capacity, 17);
  EXPECT_EQ(config->max_upload_bytes, 1000u);
  EXPECT_EQ(config->max_total_bytes, 25000u);
  EXPECT_EQ(config->cache_bytes, 0u);
  EXPECT_EQ(config->region_max_voxels, 1234u);
  EXPECT_EQ(config->region_max_reply_bytes, 5678u);
  EXPECT_EQ(config->max_concurrent_uploads, 3u);
  EXPECT_EQ(config->max_watchers, 9u);
  EXPECT_EQ(config->log_level, "debug");
  EXPECT_DOUBLE_EQ(config->shutdown_grace_seconds, 2.5);
  EXPECT_TRUE(ValidateConfig(*config).ok());
}

TEST(ConfigTest, DefaultsAreValid) {
  const ServerConfig defaults;
  EXPECT_EQ(defaults.listen, "127.0.0.1:50051");
  EXPECT_EQ(defaults.db, "./var/atlas.db");
  EXPECT_EQ(defaults.max_upload_bytes, 512ull << 20);
  EXPECT_EQ(defaults.max_total_bytes, 0u);  // no cap
  EXPECT_EQ(defaults.cache_bytes, 1ull << 30);
  EXPECT_TRUE(ValidateConfig(defaults).ok());
  EXPECT_GE(EffectiveWorkers(defaults), 1);
}

TEST(ConfigTest, EmptyYamlKeepsBase) {
  ServerConfig base;
  base.workers = 5;
  auto config = ParseConfigYaml("", base);
  ASSERT_TRUE(config.ok());
  EXPECT_EQ(config->workers, 5);
}

TEST(ConfigTest, UnknownKeyIsRefusedByName) {
  auto config = ParseConfigYaml("listen: 127.0.0.1:1\nworkerz: 2\n", ServerConfig{});
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(config.status().message().find("workerz"), std::string::npos);
}

TEST(ConfigTest, IllTypedValueIsRefusedByName) {
  for (const std::string& yaml :
       {std::string("workers: many\n"), std::string("cache_bytes: -1\n"),
        std::string("max_total_bytes: -5\n"), std::string("max_upload_bytes: [1, 2]\n"),
        std::string("shutdown_grace_seconds: soon\n"), std::string("listen: {a: b}\n")}) {
    auto config = ParseConfigYaml(yaml, ServerConfig{});
    ASSERT_FALSE(config.ok()) << yaml;
    const std::string key = yaml.substr(0, yaml.find(':'));
    EXPECT_NE(config.status().message().find(key), std::string::npos)
        << yaml << " -> " << config.status().message();
  }
}

TEST(ConfigTest, BrokenYamlIsRefused) {
  auto config = ParseConfigYaml("listen: [unclosed\n", ServerConfig{});
  EXPECT_FALSE(config.ok());
}

TEST(ConfigTest, BadValuesFailValidationNamingTheKey) {
  struct Case {
    std::string key;
    ServerConfig config;
  };
  std::vector<Case> cases;
  ServerConfig c;
  c.listen = "localhost";
  cases.push_back({"listen", c});
  c = {};
  c.listen = "127.0.0.1:70000";
  cases.push_back({"listen", c});
  c = {};
  c.listen = "127.0.0.1:port";
  cases.push_back({"listen", c});
  c = {};
  c.queue_capacity = 0;
  cases.push_back({"queue_capacity", c});
  c = {};
  c.workers = -1;
  cases.push_back({"workers", c});
  c = {};
  c.log_level = "loud";
  cases.push_back({"log_level", c});
  c = {};
  c.max_upload_bytes = 0;
  cases.push_back({"max_upload_bytes", c});
  c = {};
  c.max_watchers = 0;
  cases.push_back({"max_watchers", c});
  c = {};
  c.max_concurrent_uploads = 0;
  cases.push_back({"max_concurrent_uploads", c});
  c = {};
  c.region_max_voxels = 0;
  cases.push_back({"region_max_voxels", c});
  c = {};
  c.region_max_reply_bytes = 0;
  cases.push_back({"region_max_reply_bytes", c});
  c = {};
  c.shutdown_grace_seconds = -1;
  cases.push_back({"shutdown_grace_seconds", c});
  c = {};
  c.db = "";
  cases.push_back({"db", c});
  for (const auto& test_case : cases) {
    const absl::Status status = ValidateConfig(test_case.config);
    ASSERT_FALSE(status.ok()) << test_case.key;
    EXPECT_NE(status.message().find("'" + test_case.key + "'"), std::string::npos)
        << status.message();
  }
}

TEST(ConfigTest, HostPortParsing) {
  auto v4 = ParseHostPort("127.0.0.1:0");
  ASSERT_TRUE(v4.ok());
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, 0);
  auto v6 = ParseHostPort("[::1]:50051");
  ASSERT_TRUE(v6.ok());
  EXPECT_EQ(v6->host, "[::1]");
  EXPECT_EQ(v6->port, 50051);
  EXPECT_FALSE(ParseHostPort(":50051").ok());
  EXPECT_FALSE(ParseHostPort("host:").ok());
  EXPECT_FALSE(ParseHostPort("::1:5").ok());
}

TEST(ConfigTest, CommandLineDefaultsAndOverrides) {
  {
    const char* argv[] = {"atlasd"};
    const CommandLine line = ParseCommandLine(1, argv);
    ASSERT_FALSE(line.exit_code.has_value()) << line.exit_message;
    EXPECT_EQ(line.config.db, "./var/atlas.db");
    EXPECT_EQ(line.config.listen, "127.0.0.1:50051");
  }
  {
    const char* argv[] = {"atlasd",      "--db",        "a.db", "--listen",
                          "127.0.0.1:0", "--port-file", "p.txt"};
    const CommandLine line = ParseCommandLine(7, argv);
    ASSERT_FALSE(line.exit_code.has_value()) << line.exit_message;
    EXPECT_EQ(line.config.db, "a.db");
    EXPECT_EQ(line.config.listen, "127.0.0.1:0");
    EXPECT_EQ(line.port_file, "p.txt");
  }
  {
    const char* argv[] = {"atlasd", "--listen", "nowhere"};
    const CommandLine line = ParseCommandLine(3, argv);
    ASSERT_TRUE(line.exit_code.has_value());
    EXPECT_NE(*line.exit_code, 0);
    EXPECT_NE(line.exit_message.find("listen"), std::string::npos);
  }
  {
    const char* argv[] = {"atlasd", "--version"};
    const CommandLine line = ParseCommandLine(2, argv);
    ASSERT_TRUE(line.exit_code.has_value());
    EXPECT_EQ(*line.exit_code, 0);
    EXPECT_NE(line.exit_message.find("atlasd"), std::string::npos);
  }
  {
    const char* argv[] = {"atlasd", "--config", "/nonexistent/atlasd.yaml"};
    const CommandLine line = ParseCommandLine(3, argv);
    ASSERT_TRUE(line.exit_code.has_value());
    EXPECT_NE(*line.exit_code, 0);
  }
}

constexpr const char* kSecureYaml =
    "listen: 0.0.0.0:6000\n"
    "auth: on\n"
    "tokens:\n"
    "  - {name: r1, role: robot, robot_id: robot-1,\n"
    "     sha256: 0123456789abcdef0123456789abcdef0123456789abcdef0123456789ABCDEF}\n"
    "  - name: boss\n"
    "    role: admin\n"
    "    sha256: ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad\n"
    "tls: {cert_file: s.crt, key_file: s.key, client_ca_file: ca.crt}\n";

TEST(ConfigTest, AuthTokensAndTlsParse) {
  auto config = ParseConfigYaml(kSecureYaml, ServerConfig{});
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_TRUE(config->auth);
  ASSERT_EQ(config->tokens.size(), 2u);
  EXPECT_EQ(config->tokens[0].name, "r1");
  EXPECT_EQ(config->tokens[0].role, Role::kRobot);
  EXPECT_EQ(config->tokens[0].robot_id, "robot-1");
  EXPECT_EQ(config->tokens[1].role, Role::kAdmin);
  EXPECT_EQ(config->tls.cert_file, "s.crt");
  EXPECT_EQ(config->tls.key_file, "s.key");
  EXPECT_EQ(config->tls.client_ca_file, "ca.crt");
  EXPECT_TRUE(config->tls.enabled());
  EXPECT_TRUE(config->tls.requires_client_certificates());
  EXPECT_TRUE(ValidateConfig(*config).ok()) << ValidateConfig(*config);
}

TEST(ConfigTest, BadSecurityEntriesAreRefusedByName) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"auth: maybe\n", "auth"},
      {"tokens: {name: a}\n", "tokens"},
      {"tokens:\n  - {name: a, role: root, sha256: x}\n", "tokens[0].role"},
      {"tokens:\n  - {name: a, secret: x}\n", "secret"},
      {"tls: {cert: a}\n", "cert"},
      {"tls: [a]\n", "tls"},
  };
  for (const auto& [yaml, key] : cases) {
    auto config = ParseConfigYaml(yaml, ServerConfig{});
    ASSERT_FALSE(config.ok()) << yaml;
    EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument) << yaml;
    EXPECT_NE(config.status().message().find(key), std::string_view::npos) << config.status();
  }
}

TEST(ConfigTest, LoopbackHostsAreRecognised) {
  for (const char* host : {"127.0.0.1", "127.1.2.3", "localhost", "[::1]"}) {
    EXPECT_TRUE(IsLoopbackHost(host)) << host;
  }
  for (const char* host : {"0.0.0.0", "[::]", "10.0.0.1", "128.0.0.1", "127.0.0.1.example.com",
                           "127.0.0.256", "robot-gateway", ""}) {
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
  }
}

// Serving beyond loopback needs a token on every call and TLS on the wire.
TEST(ConfigTest, NonLoopbackWithoutAuthOrTlsIsRefused) {
  auto secure = ParseConfigYaml(kSecureYaml, ServerConfig{});
  ASSERT_TRUE(secure.ok()) << secure.status();

  ServerConfig open_config;
  open_config.listen = "0.0.0.0:50051";
  const absl::Status no_auth = ValidateConfig(open_config);
  EXPECT_EQ(no_auth.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(no_auth.message().find("'auth'"), std::string_view::npos) << no_auth;
  EXPECT_NE(no_auth.message().find("not loopback"), std::string_view::npos) << no_auth;

  ServerConfig no_tls = *secure;
  no_tls.tls = TlsConfig{};
  const absl::Status status = ValidateConfig(no_tls);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("'tls'"), std::string_view::npos) << status;

  // The same settings are fine on loopback: auth off is the default there, TLS optional.
  no_tls.listen = "127.0.0.1:0";
  EXPECT_TRUE(ValidateConfig(no_tls).ok());
  open_config.listen = "localhost:0";
  EXPECT_TRUE(ValidateConfig(open_config).ok());

  const char* argv[] = {"atlasd", "--listen", "0.0.0.0:0"};
  const CommandLine line = ParseCommandLine(3, argv);
  ASSERT_TRUE(line.exit_code.has_value());
  EXPECT_EQ(*line.exit_code, 2);
  EXPECT_NE(line.exit_message.find("not loopback"), std::string::npos) << line.exit_message;
}

TEST(ConfigTest, InconsistentAuthOrTlsIsRefused) {
  ServerConfig config;
  config.auth = true;
  EXPECT_NE(ValidateConfig(config).message().find("no token"), std::string_view::npos);
  config.auth = false;
  config.tls.cert_file = "s.crt";
  EXPECT_NE(ValidateConfig(config).message().find("go together"), std::string_view::npos);
  config.tls = TlsConfig{};
  config.tls.client_ca_file = "ca.crt";
  EXPECT_NE(ValidateConfig(config).message().find("client_ca_file"), std::string_view::npos);
  config.tls = TlsConfig{};
  config.tokens = {{"robot", Role::kRobot, "", std::string(64, 'a')}};
  EXPECT_NE(ValidateConfig(config).message().find("robot_id"), std::string_view::npos);
}

TEST(ConfigTest, TlsFilesThatCannotBeReadAreNamed) {
  TlsConfig tls;
  tls.cert_file = "/nonexistent/server.crt";
  const absl::Status status = LoadTlsFiles(&tls);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_NE(status.message().find("tls.cert_file"), std::string_view::npos) << status;
  EXPECT_NE(status.message().find("/nonexistent/server.crt"), std::string_view::npos) << status;
}

TEST(ConfigTest, AlignSectionIsParsedAndChecked) {
  auto config = ParseConfigYaml(
      "cores: 4\n"
      "workers: 2\n"
      "align:\n"
      "  method: yaw-search\n"
      "  time_budget_seconds: 90\n"
      "  pair_time_budget_seconds: 12.5\n"
      "  max_candidates: 3\n"
      "  threads_per_alignment: 2\n"
      "  prepared_cache_bytes: 1000\n",
      ServerConfig{});
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->align.method, "yaw-search");
  EXPECT_DOUBLE_EQ(config->align.time_budget_seconds, 90.0);
  EXPECT_DOUBLE_EQ(config->align.pair_time_budget_seconds, 12.5);
  EXPECT_EQ(config->align.max_candidates, 3);
  EXPECT_EQ(config->align.threads_per_alignment, 2);
  EXPECT_EQ(config->align.prepared_cache_bytes, 1000u);
  EXPECT_TRUE(ValidateConfig(*config).ok()) << ValidateConfig(*config);
  EXPECT_EQ(EffectiveWorkers(*config), 2);
}

TEST(ConfigTest, AlignSectionErrorsNameTheDottedKey) {
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"align:\n  max_candidatez: 3\n", "align.max_candidatez"},
           {"align:\n  max_candidates: many\n", "align.max_candidates"},
           {"align:\n  time_budget_seconds: [1]\n", "align.time_budget_seconds"},
           {"align: 3\n", "align"}}) {
    auto config = ParseConfigYaml(yaml, ServerConfig{});
    ASSERT_FALSE(config.ok()) << yaml;
    EXPECT_NE(config.status().message().find("'" + key + "'"), std::string::npos)
        << config.status().message();
  }
  ServerConfig bad;
  bad.align.method = "magic";
  EXPECT_NE(ValidateConfig(bad).message().find("'align.method'"), std::string::npos);
  bad = {};
  bad.align.max_candidates = 0;
  EXPECT_NE(ValidateConfig(bad).message().find("'align.max_candidates'"), std::string::npos);
  bad = {};
  bad.align.pair_time_budget_seconds = 0;
  EXPECT_NE(ValidateConfig(bad).message().find("'align.pair_time_budget_seconds'"),
            std::string::npos);
}

TEST(ConfigTest, ThreadBudgetNeverExceedsTheCoresGiven) {
  ServerConfig config;
  config.cores = 4;
  config.align.threads_per_alignment = 2;
  EXPECT_EQ(EffectiveWorkers(config), 2);  // derived: 4 cores / 2 threads
  config.workers = 2;
  EXPECT_TRUE(ValidateConfig(config).ok());
  config.workers = 3;  // 3 x 2 > 4
  const absl::Status status = ValidateConfig(config);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("'workers'"), std::string::npos) << status.message();
  config.workers = 0;
  config.align.threads_per_alignment = 5;
  EXPECT_NE(ValidateConfig(config).message().find("'align.threads_per_alignment'"),
            std::string::npos);
}

TEST(ConfigTest, EveryKeyHasAFlagAndFlagsOverrideTheFile) {
  const std::string dir = std::filesystem::temp_directory_path() / "atlas_config_test";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/atlasd.yaml";
  std::ofstream(file) << "shutdown_grace_seconds: 3\nalign:\n  max_candidates: 5\n";
  const char* argv[] = {"atlasd",     "--config",
                        file.c_str(), "--align-method",
                        "yaw-search", "--align-threads",
                        "1",          "--cores",
                        "2",          "--shutdown-grace-seconds",
                        "1.5",        "--align-max-candidates",
                        "7"};
  const CommandLine line = ParseCommandLine(13, argv);
  ASSERT_FALSE(line.exit_code.has_value()) << line.exit_message;
  EXPECT_EQ(line.config.align.method, "yaw-search");
  EXPECT_EQ(line.config.align.threads_per_alignment, 1);
  EXPECT_EQ(line.config.cores, 2);
  EXPECT_DOUBLE_EQ(line.config.shutdown_grace_seconds, 1.5);
  EXPECT_EQ(line.config.align.max_candidates, 7);

  const char* bad[] = {"atlasd", "--align-max-candidates", "lots"};
  const CommandLine refused = ParseCommandLine(3, bad);
  ASSERT_TRUE(refused.exit_code.has_value());
  EXPECT_NE(refused.exit_message.find("align.max_candidates"), std::string::npos)
      << refused.exit_message;
  std::filesystem::remove_all(dir);
}

TEST(ConfigTest, AlignerParamsComeFromTheParamsFileAndTheSection) {
  const std::string dir = std::filesystem::temp_directory_path() / "atlas_params_test";
  std::filesystem::create_directories(dir);
  AlignConfig align;
  align.method = "default";
  align.pair_time_budget_seconds = 7;
  align.threads_per_alignment = 1;
  auto defaults = AlignerParamsFromConfig(align);
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  EXPECT_DOUBLE_EQ(defaults->time_budget_seconds, 7.0);
  EXPECT_EQ(defaults->threads, 1);

  align.params_file = dir + "/params.json";
  std::ofstream(align.params_file) << R"({"time_budget_seconds": 99, "no_such": {"key": 1}})";
  auto unknown = AlignerParamsFromConfig(align);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("'align.params_file'"), std::string::npos);
  EXPECT_NE(unknown.status().message().find("no_such.key"), std::string::npos)
      << unknown.status().message();

  std::ofstream(align.params_file) << "{not json";
  EXPECT_FALSE(AlignerParamsFromConfig(align).ok());
  align.params_file = dir + "/missing.json";
  EXPECT_FALSE(AlignerParamsFromConfig(align).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atlas::server
