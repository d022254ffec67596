// Runs a child process with captured stdout / stderr, for the tests that drive the real
// atlasctl and atlasd binaries. Test helper; not thread-safe.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace atlas::client::testing {

struct ProcessResult {
  int exit_code = -1;  // -1 when the child was killed or could not start
  std::string out;
  std::string err;
};

// Runs argv (argv[0] = binary path) to completion; kills it after timeout_seconds.
ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_seconds = 600.0);

// A background child (a server) whose output goes to the given files.
struct BackgroundProcess {
  pid_t pid = -1;
};
BackgroundProcess StartProcess(const std::vector<std::string>& argv, const std::string& out_path,
                               const std::string& err_path);
// SIGTERM, then SIGKILL if the child has not exited after grace_seconds. Returns its exit code
// (-1 if killed by a signal).
int StopProcess(BackgroundProcess& process, double grace_seconds = 10.0);

// atlasd on 127.0.0.1:0 with its database, port file and logs (atlasd.out / .err) in `dir`;
// waits (bounded, 60 s) until it reports the port it bound. port is empty if it never did.
struct Atlasd {
  BackgroundProcess process;
  std::string port;
};
Atlasd StartAtlasd(const std::string& atlasd_path, const std::string& dir);

// A fresh directory under $TMPDIR (or /tmp), removed by RemoveTree.
std::string MakeTempDir(const std::string& prefix);
void RemoveTree(const std::string& path);

std::string ReadWholeFile(const std::string& path);
void WriteWholeFile(const std::string& path, const std::string& bytes);

// Lines of `text` without the trailing empty one.
std::vector<std::string> Lines(const std::string& text);

}  // namespace atlas::client::testing
