#include "pg_connection.h"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "pg_status.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

absl::Status ErrorFromResult(const PGresult* result, pg_conn* conn, std::string_view what) {
  const char* sqlstate = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const char* message =
      result != nullptr ? PQresultErrorField(result, PG_DIAG_MESSAGE_PRIMARY) : nullptr;
  std::string text = message != nullptr ? message : PQerrorMessage(conn);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const std::string state = sqlstate != nullptr ? sqlstate : "";
  return absl::Status(StatusCodeForSqlState(state),
                      Cat("storage: ", what, ": ", text, " (postgresql ",
                          state.empty() ? std::string("client") : state, ")"));
}

// libpq prints server notices to stderr by default; a library must not print.
void IgnoreNotice(void* /*arg*/, const char* /*message*/) {}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// bytea in text form is "\x" then two hex digits per byte (bytea_output = hex, set per session).
std::string DecodeHexBytea(const char* text, int length) {
  if (length < 2 || text[0] != '\\' || text[1] != 'x' || length % 2 != 0) return {};
  std::string bytes;
  bytes.reserve(static_cast<size_t>(length - 2) / 2);
  for (int i = 2; i < length; i += 2) {
    const int high = HexValue(text[i]);
    const int low = HexValue(text[i + 1]);
    if (high < 0 || low < 0) return {};
    bytes.push_back(static_cast<char>(high * 16 + low));
  }
  return bytes;
}

}  // namespace

PgArgs& PgArgs::Text(std::string_view value) {
  if (value.find('\0') != std::string_view::npos) has_nul_ = true;
  values_.push_back({std::string(value), {}, false});
  return *this;
}

PgArgs& PgArgs::Int(int64_t value) {
  values_.push_back({std::to_string(value), {}, false});
  return *this;
}

PgArgs& PgArgs::Double(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", value);
  values_.push_back({text, {}, false});
  return *this;
}

PgArgs& PgArgs::Bytes(std::string_view value) {
  values_.push_back({{}, value, true});
  return *this;
}

PgResult::PgResult(pg_result* result, std::string what, bool binary)
    : result_(result), what_(std::move(what)), binary_(binary) {}

PgResult::PgResult(PgResult&& other) noexcept
    : result_(std::exchange(other.result_, nullptr)),
      what_(std::move(other.what_)),
      binary_(other.binary_) {}

PgResult::~PgResult() {
  if (result_ != nullptr) PQclear(result_);
}

int PgResult::rows() const { return PQntuples(result_); }

int64_t PgResult::Changes() const { return std::strtoll(PQcmdTuples(result_), nullptr, 10); }

int64_t PgRow::ColumnInt64(int column) const {
  return std::strtoll(PQgetvalue(result_->result_, row_, column), nullptr, 10);
}

double PgRow::ColumnDouble(int column) const {
  // PostgreSQL writes the shortest text that reads back to the same double (extra_float_digits
  // > 0), so strtod gives back the stored bits.
  return std::strtod(PQgetvalue(result_->result_, row_, column), nullptr);
}

std::string PgRow::ColumnText(int column) const {
  return std::string(PQgetvalue(result_->result_, row_, column),
                     static_cast<size_t>(PQgetlength(result_->result_, row_, column)));
}

std::string PgRow::ColumnBlob(int column) const {
  const char* value = PQgetvalue(result_->result_, row_, column);
  const int length = PQgetlength(result_->result_, row_, column);
  if (result_->binary_) return std::string(value, static_cast<size_t>(length));
  return DecodeHexBytea(value, length);
}

bool PgRow::ColumnIsNull(int column) const {
  return PQgetisnull(result_->result_, row_, column) != 0;
}

const std::string& PgRow::what() const { return result_->what(); }

absl::Status CheckPostgresUrl(std::string_view url) {
  char* error = nullptr;
  const std::string text(url);
  PQconninfoOption* options = PQconninfoParse(text.c_str(), &error);
  if (options == nullptr) {
    absl::Status status = absl::InvalidArgumentError(
        Cat("storage: database URL: ", error != nullptr ? error : "cannot be parsed"));
    PQfreemem(error);
    return status;
  }
  absl::Status status;
  for (const PQconninfoOption* option = options; option->keyword != nullptr; ++option) {
    const bool secret = std::strcmp(option->keyword, "password") == 0 ||
                        std::strcmp(option->keyword, "sslpassword") == 0;
    if (secret && option->val != nullptr && option->val[0] != '\0') {
      status = absl::InvalidArgumentError(
          Cat("storage: database URL: it carries a ", option->keyword,
              ", which would show on the command line and in the configuration; give it through "
              "PGPASSWORD or the password file (~/.pgpass, or PGPASSFILE) instead"));
      break;
    }
  }
  PQconninfoFree(options);
  return status;
}

absl::StatusOr<std::unique_ptr<PgConnection>> PgConnection::Open(const Params& params) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckPostgresUrl(params.url));
  // The URL comes last so that its own connect_timeout overrides the default.
  const std::string timeout = std::to_string(params.connect_timeout_s);
  const char* keywords[] = {"connect_timeout", "dbname", nullptr};
  const char* values[] = {timeout.c_str(), params.url.c_str(), nullptr};
  pg_conn* conn = PQconnectdbParams(keywords, values, /*expand_dbname=*/1);
  if (conn == nullptr) return absl::ResourceExhaustedError("storage: connect: out of memory");
  std::unique_ptr<PgConnection> connection(new PgConnection(conn, params));
  if (PQstatus(conn) != CONNECTION_OK) {
    return ErrorFromResult(nullptr, conn, "connect to the PostgreSQL atlas");
  }
  PQsetNoticeProcessor(conn, IgnoreNotice, nullptr);
  ATLAS_STORAGE_RETURN_IF_ERROR(connection->SetUpSession());
  return connection;
}

PgConnection::~PgConnection() { PQfinish(conn_); }

// Session-scoped: the server releases it when the connection ends, however the process ends.
absl::Status PgConnection::TakeServingLock() {
  const bool shared = params_.serving == AtlasServing::kShared;
  PgArgs key;
  key.Int(kAtlasServingLockKey);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgResult taken,
                                 Exec(shared ? "SELECT pg_try_advisory_lock_shared($1::bigint)"
                                             : "SELECT pg_try_advisory_lock($1::bigint)",
                                      key, "take the atlas's serving lock"));
  if (taken.rows() == 1 && taken.Row(0).ColumnText(0) == "t") return absl::OkStatus();
  return absl::FailedPreconditionError(
      shared ? "storage: the PostgreSQL atlas is held by a tool that needs it alone (atlasd "
               "migrate reading it); start the node when it is done"
             : "storage: the PostgreSQL atlas is served by another atlasd (it holds the atlas's "
               "serving lock); stop every atlasd node serving it first");
}

std::vector<PgConnection::Notification> PgConnection::TakeNotifications() {
  std::vector<Notification> taken;
  while (PGnotify* notify = PQnotifies(conn_)) {
    taken.push_back({notify->relname, notify->extra});
    PQfreemem(notify);
  }
  return taken;
}

absl::Status PgConnection::Listen(const char* channel) {
  ATLAS_STORAGE_RETURN_IF_ERROR(EnsureConnected());
  const std::string sql = Cat("LISTEN ", channel);
  return ExecFixed(sql.c_str(), Cat("listen on channel ", channel));
}

absl::StatusOr<std::vector<PgConnection::Notification>> PgConnection::WaitNotifications(
    int timeout_ms) {
  std::vector<Notification> taken = TakeNotifications();
  if (!taken.empty()) return taken;
  const int socket = PQsocket(conn_);
  if (socket < 0 || PQstatus(conn_) != CONNECTION_OK) {
    return absl::UnavailableError("storage: wait for notifications: the connection is lost");
  }
  pollfd wait{socket, POLLIN, 0};
  const int ready = ::poll(&wait, 1, timeout_ms);
  if (ready < 0 && errno != EINTR) {
    return absl::UnavailableError(Cat("storage: wait for notifications: ", std::strerror(errno)));
  }
  if (ready > 0 && PQconsumeInput(conn_) == 0) {
    return ErrorFromResult(nullptr, conn_, "read notifications");
  }
  return TakeNotifications();
}

absl::Status PgConnection::SetUpSession() {
  PgArgs args;
  args.Text(std::to_string(params_.lock_timeout_ms));
  ATLAS_STORAGE_RETURN_IF_ERROR(Exec("SELECT set_config('lock_timeout', $1, false), "
                                     "set_config('extra_float_digits', '3', false), "
                                     "set_config('bytea_output', 'hex', false), "
                                     "set_config('client_min_messages', 'warning', false)",
                                     args, "set the session up")
                                    .status());
  return params_.serving != AtlasServing::kNone ? TakeServingLock() : absl::OkStatus();
}

absl::Status PgConnection::EnsureConnected() {
  if (PQstatus(conn_) == CONNECTION_OK || InTransaction()) return absl::OkStatus();
  PQreset(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) {
    return ErrorFromResult(nullptr, conn_, "reconnect to the PostgreSQL atlas");
  }
  prepared_.clear();  // prepared statements live in the session that was lost
  return SetUpSession();
}

absl::StatusOr<std::string> PgConnection::Prepared(const char* sql, int params,
                                                   std::string_view what) {
  const auto found = prepared_.find(std::string_view(sql));
  if (found != prepared_.end()) return found->second;
  std::string name = Cat("atlas_", prepared_.size() + 1);
  PGresult* result = PQprepare(conn_, name.c_str(), sql, params, nullptr);
  const bool ok = result != nullptr && PQresultStatus(result) == PGRES_COMMAND_OK;
  absl::Status status = ok ? absl::OkStatus() : ErrorFromResult(result, conn_, what);
  PQclear(result);
  ATLAS_STORAGE_RETURN_IF_ERROR(status);
  prepared_.emplace(sql, name);
  return name;
}

absl::StatusOr<PgResult> PgConnection::Exec(const char* sql, const PgArgs& args,
                                            std::string_view what, bool binary_result) {
  if (args.has_nul_) {
    return absl::InvalidArgumentError(
        Cat("storage: ", what, ": a text value holds a NUL byte, which PostgreSQL cannot store"));
  }
  ATLAS_STORAGE_RETURN_IF_ERROR(EnsureConnected());
  const int count = static_cast<int>(args.values_.size());
  ATLAS_STORAGE_ASSIGN_OR_RETURN(const std::string name, Prepared(sql, count, what));
  std::vector<const char*> values(args.values_.size());
  std::vector<int> lengths(args.values_.size());
  std::vector<int> formats(args.values_.size());
  for (size_t i = 0; i < args.values_.size(); ++i) {
    const PgArgs::Value& value = args.values_[i];
    values[i] = value.is_binary ? value.binary.data() : value.text.c_str();
    lengths[i] = static_cast<int>(value.is_binary ? value.binary.size() : value.text.size());
    formats[i] = value.is_binary ? 1 : 0;
  }
  PGresult* result = PQexecPrepared(conn_, name.c_str(), count, values.data(), lengths.data(),
                                    formats.data(), binary_result ? 1 : 0);
  const ExecStatusType status = result != nullptr ? PQresultStatus(result) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    absl::Status error = ErrorFromResult(result, conn_, what);
    PQclear(result);
    return error;
  }
  return PgResult(result, std::string(what), binary_result);
}

absl::Status PgConnection::ExecFixed(const char* sql, std::string_view what) {
  PGresult* result = PQexec(conn_, sql);
  const ExecStatusType status = result != nullptr ? PQresultStatus(result) : PGRES_FATAL_ERROR;
  absl::Status outcome = absl::OkStatus();
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    outcome = ErrorFromResult(result, conn_, what);
  }
  PQclear(result);
  return outcome;
}

bool PgConnection::InTransaction() const {
  const PGTransactionStatusType status = PQtransactionStatus(conn_);
  return status == PQTRANS_INTRANS || status == PQTRANS_INERROR || status == PQTRANS_ACTIVE;
}

bool PgConnection::TransactionFailed() const {
  return PQtransactionStatus(conn_) == PQTRANS_INERROR;
}

}  // namespace atlas::storage::internal
