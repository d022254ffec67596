#include "process_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace atlas::client::testing {
namespace {

pid_t Spawn(const std::vector<std::string>& argv, int out_fd, int err_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int null_fd = open("/dev/null", O_RDONLY);
    dup2(null_fd, STDIN_FILENO);
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int ExitCodeOf(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// Waits for pid with a bound; returns the exit code or nullopt-like -2 on timeout.
int WaitBounded(pid_t pid, double timeout_seconds) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(timeout_seconds * 1000));
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return ExitCodeOf(status);
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() >= deadline) return -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

std::string MakeTempDir(const std::string& prefix) {
  const char* base = std::getenv("TMPDIR");
  std::string templ =
      std::string(base != nullptr && *base ? base : "/tmp") + "/" + prefix + "XXXXXX";
  if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return templ;
}

void RemoveTree(const std::string& path) {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteWholeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_seconds) {
  const std::string dir = MakeTempDir("atlasctl_run_");
  const std::string out_path = dir + "/out";
  const std::string err_path = dir + "/err";
  const int out_fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  const int err_fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ProcessResult result;
  const pid_t pid = Spawn(argv, out_fd, err_fd);
  close(out_fd);
  close(err_fd);
  if (pid > 0) {
    result.exit_code = WaitBounded(pid, timeout_seconds);
    if (result.exit_code == -2) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
      result.exit_code = -1;
    }
  }
  result.out = ReadWholeFile(out_path);
  result.err = ReadWholeFile(err_path);
  RemoveTree(dir);
  return result;
}

BackgroundProcess StartProcess(const std::vector<std::string>& argv, const std::string& out_path,
                               const std::string& err_path) {
  const int out_fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  const int err_fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  BackgroundProcess p;
  p.pid = Spawn(argv, out_fd, err_fd);
  close(out_fd);
  close(err_fd);
  return p;
}

int StopProcess(BackgroundProcess& process, double grace_seconds) {
  if (process.pid <= 0) return -1;
  kill(process.pid, SIGTERM);
  int code = WaitBounded(process.pid, grace_seconds);
  if (code == -2) {
    kill(process.pid, SIGKILL);
    waitpid(process.pid, nullptr, 0);
    code = -1;
  }
  process.pid = -1;
  return code;
}

namespace {

// The port from the port file, else from atlasd's "listening on HOST:PORT" line; "" until known.
std::string ReportedPort(const std::string& dir) {
  std::string text = ReadWholeFile(dir + "/port");
  if (text.empty()) {
    const std::string out = ReadWholeFile(dir + "/atlasd.out") + ReadWholeFile(dir + "/atlasd.err");
    const size_t at = out.find("listening on ");
    if (at != std::string::npos && out.find('\n', at) != std::string::npos) {
      text = out.substr(at + 13, out.find('\n', at) - at - 13);
    }
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const size_t colon = text.rfind(':');
  const std::string port = colon == std::string::npos ? text : text.substr(colon + 1);
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos || port == "0") {
    return "";
  }
  return port;
}

}  // namespace

Atlasd StartAtlasd(const std::string& atlasd_path, const std::string& dir) {
  Atlasd atlasd;
  atlasd.process = StartProcess({atlasd_path, "--db", dir + "/atlas.db", "--listen", "127.0.0.1:0",
                                 "--port-file", dir + "/port"},
                                dir + "/atlasd.out", dir + "/atlasd.err");
  for (int i = 0; i < 600 && atlasd.port.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    atlasd.port = ReportedPort(dir);
  }
  return atlasd;
}

}  // namespace atlas::client::testing
