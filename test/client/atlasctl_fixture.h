// A real atlasd on 127.0.0.1:0 (one per test suite, temporary database) and the real atlasctl
// binary run against it, for the process tests of the subcommands that talk to a server.
// ATLASCTL_PATH and ATLASD_PATH are defined by the build.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process_runner.h"

namespace atlas::client {

class AtlasctlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("atlasctl_");
    testing::Atlasd atlasd = testing::StartAtlasd(ATLASD_PATH, dir_);
    server_ = atlasd.process;
    port_ = atlasd.port;
  }

  static void TearDownTestSuite() {
    testing::StopProcess(server_);
    testing::RemoveTree(dir_);
  }

  void SetUp() override {
    ASSERT_FALSE(port_.empty()) << "atlasd did not report a port; stderr:\n"
                                << testing::ReadWholeFile(dir_ + "/atlasd.err");
  }

  static testing::ProcessResult Ctl(std::vector<std::string> args, double timeout_seconds = 600.0) {
    std::vector<std::string> argv = {ATLASCTL_PATH, "--server", "127.0.0.1:" + port_};
    argv.insert(argv.end(), args.begin(), args.end());
    return testing::RunProcess(argv, timeout_seconds);
  }

  static nlohmann::json ListJson() {
    const testing::ProcessResult r = Ctl({"list", "--json"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }

  static void ExpectOneErrorLine(const testing::ProcessResult& r, int exit_code,
                                 const std::string& prefix) {
    EXPECT_EQ(r.exit_code, exit_code) << r.err;
    const std::vector<std::string> lines = testing::Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind(prefix, 0), 0u) << lines[0];
  }

  static inline std::string dir_;
  static inline std::string port_;
  static inline testing::BackgroundProcess server_;
};

// 16 row-major numbers of a JSON array.
inline Eigen::Matrix4d MatrixOf(const nlohmann::json& a) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = a.at(i).get<double>();
  return m;
}

}  // namespace atlas::client
