// A throw-away PostgreSQL server for tests: initdb into a fresh temporary directory, pg_ctl start
// listening only on a Unix socket in that directory, a fresh database per test, pg_ctl stop and
// the directory removed when the test binary ends. PostgreSQL refuses to run as root, so when
// the tests run as root (as CI does) the server's commands run as the unprivileged `postgres`
// user (or `nobody`) through runuser, in a directory that user owns.
//
// The server binaries are found at configure time (ATLAS_PG_BINDIR); when they are missing
// Shared() fails with a message saying what to install, so a PostgreSQL test fails instead of
// being skipped.
//
// Thread safety: NOT thread-safe; use from the test thread.
#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace atlas::test_pg {

class PgTestServer {
 public:
  // The one server of this test binary, started on first use and stopped at exit. Every call
  // after a failed start returns the same error without trying again.
  static absl::StatusOr<PgTestServer*> Shared();

  // Creates an empty database and returns its URL ("postgresql://atlas@<socket dir>:port/name").
  absl::StatusOr<std::string> CreateDatabase();
  // The URL of database `name` on this server.
  std::string Url(const std::string& name) const;
  // The directory holding the data, the socket and the server log.
  const std::string& directory() const { return directory_; }

  // Runs fixed SQL on the database at `url` and returns the first column of the first row
  // ("" when the statement returns no rows), for tests that look behind AtlasDb's back.
  static absl::StatusOr<std::string> Query(const std::string& url, const std::string& sql);

  ~PgTestServer();
  PgTestServer(const PgTestServer&) = delete;
  PgTestServer& operator=(const PgTestServer&) = delete;

 private:
  PgTestServer() = default;
  absl::Status Start();
  void Stop();

  std::string directory_;
  std::string run_as_;  // user the server runs as when the tests run as root, else ""
  bool running_ = false;
  int databases_ = 0;
};

}  // namespace atlas::test_pg
