// One libpq connection to a PostgreSQL atlas, with the statements it ran prepared once and kept
// by their SQL text, and the values they bind and return:
//   PgArgs    the parameters of one statement ($1, $2, ...), text or binary (bytea);
//   PgResult  a finished statement's rows (RAII over PGresult);
//   PgRow     one row, read by column position as the SQLite Statement reads its columns.
// Every error names the statement's purpose (`what`) and carries the server's message and its
// SQLSTATE, mapped to the absl code the SQLite backend gives for the same failure.
//
// Thread safety: NOT thread-safe. A connection is used by one thread at a time.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"

struct pg_conn;
struct pg_result;

namespace atlas::storage::internal {

class PgArgs {
 public:
  PgArgs& Text(std::string_view value);  // copied; a NUL byte in it is refused at Exec
  PgArgs& Int(int64_t value);
  PgArgs& Double(double value);  // sent with 17 significant digits: exact
  // bytea, sent binary and not copied: `value` must stay alive until Exec returns.
  PgArgs& Bytes(std::string_view value);

 private:
  friend class PgConnection;
  struct Value {
    std::string text;         // text format
    std::string_view binary;  // binary format, borrowed
    bool is_binary = false;
  };
  std::vector<Value> values_;
  bool has_nul_ = false;
};

class PgResult;

// One row of a PgResult; valid while the result lives.
class PgRow {
 public:
  PgRow(const PgResult& result, int row) : result_(&result), row_(row) {}
  int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  // bytea: the bytes (hex text decoded, or as sent in a binary result); "" when malformed,
  // which a decoder then refuses by its length.
  std::string ColumnBlob(int column) const;
  bool ColumnIsNull(int column) const;
  const std::string& what() const;

 private:
  const PgResult* result_;
  int row_;
};

class PgResult {
 public:
  PgResult(pg_result* result, std::string what, bool binary);
  PgResult(PgResult&& other) noexcept;
  PgResult& operator=(PgResult&&) = delete;
  PgResult(const PgResult&) = delete;
  ~PgResult();

  int rows() const;
  PgRow Row(int row) const { return PgRow(*this, row); }
  // Rows an INSERT / UPDATE / DELETE touched.
  int64_t Changes() const;
  const std::string& what() const { return what_; }

 private:
  friend class PgRow;
  pg_result* result_;
  std::string what_;
  bool binary_;
};

// The key of the session-scoped advisory lock a serving connection holds ("served"): shared by
// every atlasd node, exclusive for a tool that must be alone.
inline constexpr int64_t kAtlasServingLockKey = 0x736572766564;

using AtlasServing = AtlasDb::Params::Serving;

class PgConnection {
 public:
  struct Params {
    std::string url;             // "postgresql://USER@HOST:PORT/DBNAME", no password
    int lock_timeout_ms = 5000;  // how long a statement waits for a lock (0 = forever)
    int connect_timeout_s = 10;  // unless the URL sets connect_timeout
    // Which hold on the atlas's serving lock to take (AtlasDb::Params::serving).
    AtlasServing serving = AtlasServing::kNone;
  };
  // A notification received on a channel this connection listens on.
  struct Notification {
    std::string channel;
    std::string payload;
  };
  // Connects and sets the session up (lock timeout, exact float output, hex bytea).
  // INVALID_ARGUMENT for a malformed URL or one carrying a password; UNAVAILABLE when the
  // server cannot be reached or refuses the connection.
  static absl::StatusOr<std::unique_ptr<PgConnection>> Open(const Params& params);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // Runs one parameterised statement, prepared on first use and kept by its SQL text. A binary
  // result returns bytea columns as raw bytes (for the blob chunks).
  absl::StatusOr<PgResult> Exec(const char* sql, const PgArgs& args, std::string_view what,
                                bool binary_result = false);
  // Runs fixed SQL without parameters: transaction control and the migration scripts (which
  // hold several statements, so they cannot be prepared).
  absl::Status ExecFixed(const char* sql, std::string_view what);
  // True inside BEGIN ... COMMIT (or in a failed transaction awaiting its ROLLBACK).
  bool InTransaction() const;
  // True when the open transaction hit an error and can only roll back.
  bool TransactionFailed() const;
  // Outside a transaction: reconnects when the server closed the connection (a restart of the
  // server, a broken network), so one lost connection does not fail every later call.
  absl::Status EnsureConnected();
  // Outside a transaction: LISTEN on `channel` (a fixed identifier). A reconnect ends it.
  absl::Status Listen(const char* channel);
  // The notifications received so far, waiting up to `timeout_ms` for the first when none are.
  // UNAVAILABLE when the connection was lost (listening must start again after a reconnect).
  absl::StatusOr<std::vector<Notification>> WaitNotifications(int timeout_ms);

 private:
  PgConnection(pg_conn* conn, Params params) : conn_(conn), params_(std::move(params)) {}
  absl::Status SetUpSession();
  absl::Status TakeServingLock();
  std::vector<Notification> TakeNotifications();
  absl::StatusOr<std::string> Prepared(const char* sql, int params, std::string_view what);

  pg_conn* conn_;
  Params params_;
  std::map<std::string, std::string, std::less<>> prepared_;  // SQL -> statement name
};

// INVALID_ARGUMENT when `url` does not parse or carries a password (password or sslpassword).
absl::Status CheckPostgresUrl(std::string_view url);

}  // namespace atlas::storage::internal
