// Tokens made by the real `atlasctl token new` and a real atlasd started with them (auth on), for
// the process tests that need robot and admin rights. ATLASCTL_PATH and ATLASD_PATH are defined
// by the build. Test helper; not thread-safe.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "process_runner.h"

namespace atlas::client::testing {

struct MadeToken {
  std::string token;
  std::string config_line;  // the entry to paste under `tokens:`
};

inline MadeToken TokenNew(const std::vector<std::string>& args) {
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

// The real atlasctl against ADDRESS, run through env(1) with the extra `env` entries
// (NAME=value) set; 120 s at most.
inline ProcessResult CtlAt(const std::string& address, const std::vector<std::string>& args,
                           const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv = {"/usr/bin/env"};
  argv.insert(argv.end(), env.begin(), env.end());
  argv.insert(argv.end(), {ATLASCTL_PATH, "--server", address});
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProcess(argv, 120);
}

// An atlasd config on 127.0.0.1:0 with auth on and these tokens.
inline std::string AuthConfig(const std::vector<MadeToken>& tokens) {
  std::string yaml = "listen: 127.0.0.1:0\nworkers: 1\nauth: on\ntokens:\n";
  for (const MadeToken& made : tokens) yaml += made.config_line + "\n";
  return yaml;
}

// A running atlasd on DIR/atlas.db with the given config text, stopped when this goes away.
class Daemon {
 public:
  Daemon(const std::string& dir, const std::string& config_text) : dir_(dir) {
    WriteWholeFile(dir + "/atlasd.yaml", config_text);
    process_ = StartProcess({ATLASD_PATH, "--config", dir + "/atlasd.yaml", "--db",
                             dir + "/atlas.db", "--port-file", dir + "/port"},
                            dir + "/atlasd.out", dir + "/atlasd.err");
    for (int i = 0; i < 600 && address_.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::string text = ReadWholeFile(dir + "/port");
      if (!text.empty() && text.back() == '\n') address_ = text.substr(0, text.size() - 1);
    }
  }
  ~Daemon() { StopProcess(process_); }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  const std::string& address() const { return address_; }
  std::string Errors() const { return ReadWholeFile(dir_ + "/atlasd.err"); }

 private:
  std::string dir_;
  BackgroundProcess process_;
  std::string address_;
};

}  // namespace atlas::client::testing
