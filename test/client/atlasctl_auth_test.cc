// atlasctl against a real atlasd with auth on: tokens made by `atlasctl token new`, their lines
// pasted into the config, then --token / ATLAS_TOKEN on every call, robot and admin rights, and
// TLS with a CA made at test time (--tls-ca). atlasd listens on 127.0.0.1:0 only; its refusal
// to serve 0.0.0.0 without auth is checked before it binds anything.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "auth_daemon.h"
#include "process_runner.h"

namespace atlas::client {
namespace {

using testing::AuthConfig;
using testing::Daemon;
using testing::Lines;
using testing::MadeToken;
using testing::ProcessResult;
using testing::ReadWholeFile;
using testing::RunProcess;
using testing::TokenNew;

const std::string kMap = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

class AtlasctlAuthTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("atlasctl_auth_"); }
  void TearDown() override { testing::RemoveTree(dir_); }

  ProcessResult Ctl(const std::string& address, const std::vector<std::string>& args,
                    const std::vector<std::string>& env = {}) {
    return testing::CtlAt(address, args, env);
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
