// atlasctl against a real atlasd with auth on: tokens made by `atlasctl token new`, their lines
// pasted into the config, then --token / ATLAS_TOKEN on every call, robot and admin rights, and
// TLS with a CA made at test time (--tls-ca). atlasd listens on 127.0.0.1:0 only; its refusal
// to serve 0.0.0.0 without auth is checked before it binds anything.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "process_runner.h"

namespace atlas::client {
namespace {

using testing::BackgroundProcess;
using testing::Lines;
using testing::ProcessResult;
using testing::ReadWholeFile;
using testing::RunProcess;

const std::string kMap = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

struct MadeToken {
  std::string token;
  std::string config_line;
};

MadeToken TokenNew(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {ATLASCTL_PATH, "token", "new"};
  argv.insert(argv.end(), args.begin(), args.end());
  const ProcessResult r = RunProcess(argv, 60);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  MadeToken made;
  if (lines.size() == 3 && lines[0].rfind("token: ", 0) == 0) {
    made.token = lines[0].substr(7);
    made.config_line = lines[2];
  }
  EXPECT_EQ(made.token.size(), 64u) << r.out;
  return made;
}

// A running atlasd with the given config text, stopped at the end of the test.
class Daemon {
 public:
  Daemon(const std::string& dir, const std::string& config_text) : dir_(dir) {
    testing::WriteWholeFile(dir + "/atlasd.yaml", config_text);
    process_ = testing::StartProcess({ATLASD_PATH, "--config", dir + "/atlasd.yaml", "--db",
                                      dir + "/atlas.db", "--port-file", dir + "/port"},
                                     dir + "/atlasd.out", dir + "/atlasd.err");
    for (int i = 0; i < 600 && address_.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::string text = ReadWholeFile(dir + "/port");
      if (!text.empty() && text.back() == '\n') address_ = text.substr(0, text.size() - 1);
    }
  }
  ~Daemon() { testing::StopProcess(process_); }
  const std::string& address() const { return address_; }
  std::string Errors() const { return ReadWholeFile(dir_ + "/atlasd.err"); }

 private:
  std::string dir_;
  BackgroundProcess process_;
  std::string address_;
};

class AtlasctlAuthTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("atlasctl_auth_"); }
  void TearDown() override { testing::RemoveTree(dir_); }

  ProcessResult Ctl(const std::string& address, std::vector<std::string> args,
                    const std::vector<std::string>& env = {}) {
    std::vector<std::string> argv = {"/usr/bin/env"};
    argv.insert(argv.end(), env.begin(), env.end());
    argv.insert(argv.end(), {ATLASCTL_PATH, "--server", address});
    argv.insert(argv.end(), args.begin(), args.end());
    return RunProcess(argv, 120);
  }

  static std::string AuthConfig(const std::vector<MadeToken>& tokens) {
    std::string yaml = "listen: 127.0.0.1:0\nworkers: 1\nauth: on\ntokens:\n";
    for (const MadeToken& made : tokens) yaml += made.config_line + "\n";
    return yaml;
  }

  std::string dir_;
};

TEST_F(AtlasctlAuthTest, TokenNewRefusesIncompleteRequests) {
  const ProcessResult no_robot = RunProcess({ATLASCTL_PATH, "token", "new"}, 60);
  EXPECT_EQ(no_robot.exit_code, 2) << no_robot.err;
  EXPECT_NE(no_robot.err.find("--robot"), std::string::npos) << no_robot.err;
  const ProcessResult admin_robot =
      RunProcess({ATLASCTL_PATH, "token", "new", "--role", "admin", "--robot", "r"}, 60);
  EXPECT_EQ(admin_robot.exit_code, 2) << admin_robot.err;
  // Two tokens are never the same.
  EXPECT_NE(TokenNew({"--robot", "r"}).token, TokenNew({"--robot", "r"}).token);
}

TEST_F(AtlasctlAuthTest, RobotAndAdminTokensFromTokenNew) {
  const MadeToken robot1 = TokenNew({"--robot", "robot-1"});
  const MadeToken admin = TokenNew({"--role", "admin", "--name", "ops"});
  EXPECT_NE(robot1.config_line.find("robot_id: \"robot-1\""), std::string::npos);
  EXPECT_EQ(robot1.config_line.find(robot1.token), std::string::npos) << "the token leaked";
  const Daemon daemon(dir_, AuthConfig({robot1, admin}));
  ASSERT_FALSE(daemon.address().empty()) << daemon.Errors();
  const std::string& at = daemon.address();

  const ProcessResult anonymous = Ctl(at, {"list"});
  EXPECT_EQ(anonymous.exit_code, 1);
  EXPECT_NE(anonymous.err.find("UNAUTHENTICATED"), std::string::npos) << anonymous.err;

  ProcessResult r =
      Ctl(at, {"--token", robot1.token, "upload", "--robot", "robot-1", "--id", "mine", kMap});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = Ctl(at, {"upload", "--robot", "robot-2", "--id", "theirs", kMap},
          {"ATLAS_TOKEN=" + robot1.token});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("PERMISSION_DENIED"), std::string::npos) << r.err;
  r = Ctl(at, {"--token", admin.token, "upload", "--robot", "robot-2", "--id", "theirs", kMap});
  EXPECT_EQ(r.exit_code, 0) << r.err;

  r = Ctl(at, {"delete", "theirs"}, {"ATLAS_TOKEN=" + robot1.token});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("PERMISSION_DENIED"), std::string::npos) << r.err;
  r = Ctl(at, {"list"}, {"ATLAS_TOKEN=" + robot1.token});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).size(), 3u) << r.out;  // header + both submaps
  r = Ctl(at, {"--token", admin.token, "delete", "theirs"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(daemon.Errors().find("event=access_refused"), std::string::npos);
}

TEST_F(AtlasctlAuthTest, AtlasdRefusesToServeBeyondLoopbackWithoutAuth) {
  const ProcessResult r =
      RunProcess({ATLASD_PATH, "--listen", "0.0.0.0:0", "--db", dir_ + "/atlas.db"}, 60);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not loopback"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("auth"), std::string::npos) << r.err;
}

TEST_F(AtlasctlAuthTest, TlsWithTheCaOfTheServer) {
  const std::string command = std::string(ATLAS_MAKE_TEST_CERTS) + " '" + dir_ + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const MadeToken admin = TokenNew({"--role", "admin"});
  const Daemon daemon(dir_, AuthConfig({admin}) + "tls: {cert_file: " + dir_ +
                                "/server.crt, key_file: " + dir_ + "/server.key}\n");
  ASSERT_FALSE(daemon.address().empty()) << daemon.Errors();

  ProcessResult r = Ctl(daemon.address(), {"--tls-ca", dir_ + "/ca.crt", "status"},
                        {"ATLAS_TOKEN=" + admin.token});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = Ctl(daemon.address(), {"status"},
          {"ATLAS_TOKEN=" + admin.token, "ATLAS_TLS_CA=" + dir_ + "/ca.crt"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = Ctl(daemon.address(), {"--token", admin.token, "status"});
  EXPECT_EQ(r.exit_code, 1) << "plain text reached a TLS port";
  EXPECT_NE(r.err.find("UNAVAILABLE"), std::string::npos) << r.err;
  r = Ctl(daemon.address(), {"--tls-ca", dir_ + "/missing.crt", "status"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("missing.crt"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace atlas::client
