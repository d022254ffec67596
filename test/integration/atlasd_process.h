// Starting and stopping a real atlasd for the integration tests: posix_spawn with stdout and
// stderr in files, the bound address read from --port-file, bounded waits only.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace atlas::integration {

// Bounds on the waits of the tests that run a real atlasd: for it to start listening, and for
// one job to end. They only keep a broken server from hanging the suite.
inline constexpr std::chrono::seconds kStartWait{30};
inline constexpr std::chrono::minutes kJobWait{10};

struct AtlasdProcess {
  pid_t pid = -1;
  std::string address;  // HOST:PORT from the port file, empty if it never appeared
  std::string stdout_path;
  std::string stderr_path;
  std::optional<int> exit_status;  // set when it exited before listening (already reaped)
};

// Starts `atlasd_path` with `args` plus --port-file; waits up to `timeout` for the port file.
// Logs go to `log_prefix`.out / .err.
AtlasdProcess SpawnAtlasd(const std::string& atlasd_path, std::vector<std::string> args,
                          const std::string& log_prefix, std::chrono::seconds timeout);

// Waits up to `timeout` for the process to exit; its wait status, or nullopt if still running.
std::optional<int> WaitForExit(pid_t pid, std::chrono::seconds timeout);

// Sends `signal` and waits (bounded); the wait status or nullopt. A process still running after
// the timeout is killed with SIGKILL so no test leaves it behind.
std::optional<int> StopAtlasd(AtlasdProcess& process, int signal, std::chrono::seconds timeout);

std::string ReadWholeFile(const std::string& path);

}  // namespace atlas::integration
