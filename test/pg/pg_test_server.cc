#include "pg_test_server.h"

#include <fcntl.h>
#include <libpq-fe.h>
#include <pwd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace atlas::test_pg {
namespace {

constexpr int kPort = 5432;  // names the socket file only: the server listens on no TCP port
constexpr auto kCommandTimeout = std::chrono::seconds(120);

std::string BinDir() { return ATLAS_PG_BINDIR; }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs argv (as `run_as` through runuser when given), output to `log`; waits at most
// kCommandTimeout and kills the command after that.
absl::Status Run(std::vector<std::string> argv, const std::string& run_as, const std::string& log) {
  if (!run_as.empty()) argv.insert(argv.begin(), {"runuser", "-u", run_as, "--"});
  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError("pg test server: fork failed");
  if (pid == 0) {
    const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (out >= 0) {
      dup2(out, STDOUT_FILENO);
      dup2(out, STDERR_FILENO);
    }
    std::vector<char*> args;
    for (std::string& arg : argv) args.push_back(arg.data());
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + kCommandTimeout;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return absl::DeadlineExceededError("pg test server: " + argv[0] + " did not finish");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  std::string command;
  for (const std::string& arg : argv) command += arg + " ";
  return absl::InternalError("pg test server: `" + command + "` failed; its output:\n" +
                             ReadFile(log));
}

// The unprivileged user to run the server as when this process is root.
absl::StatusOr<std::string> ServerUser() {
  if (geteuid() != 0) return std::string();
  for (const char* name : {"postgres", "nobody"}) {
    if (getpwnam(name) != nullptr) return std::string(name);
  }
  return absl::FailedPreconditionError(
      "pg test server: running as root and neither user 'postgres' nor 'nobody' exists");
}

std::string PercentEncode(const std::string& path) {
  std::string encoded;
  for (const char c : path) {
    if (c == '/') {
      encoded += "%2F";
    } else {
      encoded += c;
    }
  }
  return encoded;
}

}  // namespace

absl::StatusOr<PgTestServer*> PgTestServer::Shared() {
  static std::unique_ptr<PgTestServer> server;
  static absl::Status started = [] {
    server.reset(new PgTestServer());
    return server->Start();
  }();
  if (!started.ok()) return started;
  return server.get();
}

absl::Status PgTestServer::Start() {
  const std::string bin = BinDir();
  if (bin.empty() || !std::filesystem::exists(bin + "/initdb") ||
      !std::filesystem::exists(bin + "/pg_ctl")) {
    return absl::FailedPreconditionError(
        "PostgreSQL server binaries (initdb, pg_ctl) not found (configure found '" + bin +
        "'): install them with deploy/install_deps.sh (Debian package postgresql) and run cmake "
        "again");
  }
  absl::StatusOr<std::string> user = ServerUser();
  if (!user.ok()) return user.status();
  run_as_ = *user;
  std::string pattern = (std::filesystem::temp_directory_path() / "atlas_pg_XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) return absl::InternalError("pg test server: mkdtemp");
  directory_ = pattern;
  if (!run_as_.empty()) {
    const passwd* owner = getpwnam(run_as_.c_str());
    if (chown(directory_.c_str(), owner->pw_uid, owner->pw_gid) != 0) {
      return absl::InternalError("pg test server: chown " + directory_ + " to " + run_as_);
    }
  }
  const std::string data = directory_ + "/data";
  const std::string log = directory_ + "/server.log";
  absl::Status made = Run({bin + "/initdb", "-D", data, "-U", "atlas", "--auth=trust", "-E", "UTF8",
                           "--locale=C", "--no-sync"},
                          run_as_, directory_ + "/initdb.log");
  if (!made.ok()) return made;
  // No TCP listener; the socket lives in the private directory. fsync off: a test server's
  // data need not survive a power cut, and the tests run several times faster.
  const std::string options =
      "-k " + directory_ + " -c listen_addresses= -c fsync=off -p " + std::to_string(kPort);
  absl::Status up =
      Run({bin + "/pg_ctl", "-D", data, "-l", log, "-w", "-t", "60", "-o", options, "start"},
          run_as_, directory_ + "/pg_ctl.log");
  if (!up.ok()) return absl::Status(up.code(), std::string(up.message()) + ReadFile(log));
  running_ = true;
  return absl::OkStatus();
}

void PgTestServer::Stop() {
  if (running_) {
    (void)Run({BinDir() + "/pg_ctl", "-D", directory_ + "/data", "-m", "immediate", "-w", "-t",
               "60", "stop"},
              run_as_, directory_ + "/pg_ctl.log");
    running_ = false;
  }
  if (!directory_.empty()) {
    std::error_code error;
    std::filesystem::remove_all(directory_, error);
  }
}

PgTestServer::~PgTestServer() { Stop(); }

std::string PgTestServer::Url(const std::string& name) const {
  return "postgresql://atlas@" + PercentEncode(directory_) + ":" + std::to_string(kPort) + "/" +
         name;
}

absl::StatusOr<std::string> PgTestServer::Query(const std::string& url, const std::string& sql) {
  PGconn* conn = PQconnectdb(url.c_str());
  std::string error;
  std::string answer;
  if (PQstatus(conn) != CONNECTION_OK) {
    error = PQerrorMessage(conn);
  } else {
    PGresult* result = PQexec(conn, sql.c_str());
    const ExecStatusType status = PQresultStatus(result);
    if (status == PGRES_TUPLES_OK && PQntuples(result) > 0) {
      answer = PQgetvalue(result, 0, 0);
    } else if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
      error = PQresultErrorMessage(result);
    }
    PQclear(result);
  }
  PQfinish(conn);
  if (!error.empty()) return absl::InternalError("pg test server: `" + sql + "`: " + error);
  return answer;
}

absl::StatusOr<std::string> PgTestServer::CreateDatabase() {
  // A name this helper made up (atlas_test_N): no outside text reaches the statement.
  const std::string name = "atlas_test_" + std::to_string(++databases_);
  absl::StatusOr<std::string> created =
      Query(Url("postgres"), "CREATE DATABASE " + name + " TEMPLATE template0");
  if (!created.ok()) return created.status();
  return Url(name);
}

}  // namespace atlas::test_pg
