// The private RAII helpers behind AtlasDb: Statement, Transaction, Savepoint, WriteScope,
// Connection pragmas, codec.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstring>
#include <limits>

#include "codec.h"
#include "connection.h"
#include "pragmas.h"
#include "savepoint.h"
#include "statement.h"
#include "storage_test_util.h"
#include "transaction.h"
#include "write_scope.h"

namespace atlas::storage::internal {
namespace {

using ::testing::HasSubstr;
using testing_util::ScopedTempDir;

std::unique_ptr<Connection> OpenMemory() {
  Connection::Params params;
  params.path = ":memory:";
  absl::StatusOr<std::unique_ptr<Connection>> connection = Connection::Open(params);
  EXPECT_TRUE(connection.ok()) << connection.status();
  return connection.ok() ? std::move(connection).value() : nullptr;
}

int64_t CountRows(sqlite3* db) {
  absl::StatusOr<Statement> count = Statement::Prepare(db, "SELECT COUNT(*) FROM t", "count");
  EXPECT_TRUE(count.ok()) << count.status();
  if (!count.ok() || !count->Step().value_or(false)) return -1;
  return count->ColumnInt64(0);
}

absl::Status InsertRow(sqlite3* db, int64_t x) {
  absl::StatusOr<Statement> insert =
      Statement::Prepare(db, "INSERT INTO t (x) VALUES (?1)", "insert into t");
  if (!insert.ok()) return insert.status();
  insert->BindInt64(1, x);
  return insert->Run();
}

class storage_InternalsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    connection_ = OpenMemory();
    ASSERT_NE(connection_, nullptr);
    ASSERT_EQ(
        sqlite3_exec(db(), "CREATE TABLE t (x INTEGER PRIMARY KEY)", nullptr, nullptr, nullptr),
        SQLITE_OK);
  }
  sqlite3* db() { return connection_->handle(); }
  std::unique_ptr<Connection> connection_;
};

TEST_F(storage_InternalsTest, TransactionRollsBackUnlessCommitted) {
  {
    ASSERT_OK_AND_ASSIGN(Transaction transaction, Transaction::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 1));
    EXPECT_EQ(CountRows(db()), 1);  // visible inside the transaction
  }
  EXPECT_EQ(CountRows(db()), 0);
  EXPECT_NE(sqlite3_get_autocommit(db()), 0);  // no transaction left open
  {
    ASSERT_OK_AND_ASSIGN(Transaction transaction, Transaction::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 2));
    ASSERT_STATUS_OK(transaction.Commit());
    EXPECT_EQ(transaction.Commit().code(), absl::StatusCode::kFailedPrecondition);
  }
  EXPECT_EQ(CountRows(db()), 1);
}

TEST_F(storage_InternalsTest, TransactionRollsBackEarlierWritesAfterAFailedStatement) {
  ASSERT_STATUS_OK(InsertRow(db(), 7));
  {
    ASSERT_OK_AND_ASSIGN(Transaction transaction, Transaction::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 8));
    const absl::Status duplicate = InsertRow(db(), 7);
    EXPECT_EQ(duplicate.code(), absl::StatusCode::kAlreadyExists);
    EXPECT_THAT(duplicate.message(), HasSubstr("storage: insert into t: UNIQUE constraint failed"));
  }
  EXPECT_EQ(CountRows(db()), 1);  // 8 is gone with the transaction
}

TEST_F(storage_InternalsTest, MovedTransactionRollsBackOnce) {
  {
    ASSERT_OK_AND_ASSIGN(Transaction first, Transaction::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 3));
    Transaction moved(std::move(first));
    EXPECT_EQ(first.Commit().code(), absl::StatusCode::kFailedPrecondition);  // NOLINT: moved
  }
  EXPECT_EQ(CountRows(db()), 0);
  ASSERT_OK_AND_ASSIGN(Transaction next, Transaction::Begin(db()));  // none left open
  ASSERT_STATUS_OK(next.Commit());
}

TEST_F(storage_InternalsTest, SavepointNeedsAnOpenTransaction) {
  const absl::StatusOr<Savepoint> outside = Savepoint::Begin(db());
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(sqlite3_get_autocommit(db()), 0);  // it did not start a transaction either
}

TEST_F(storage_InternalsTest, NestedSavepointsRollBackOnlyTheirOwnWrites) {
  ASSERT_OK_AND_ASSIGN(Transaction transaction, Transaction::Begin(db()));
  ASSERT_STATUS_OK(InsertRow(db(), 1));
  {
    ASSERT_OK_AND_ASSIGN(Savepoint kept, Savepoint::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 2));
    {
      ASSERT_OK_AND_ASSIGN(Savepoint dropped, Savepoint::Begin(db()));
      ASSERT_STATUS_OK(InsertRow(db(), 3));
      EXPECT_EQ(CountRows(db()), 3);
    }  // not committed: 3 is undone
    EXPECT_EQ(CountRows(db()), 2);
    {
      ASSERT_OK_AND_ASSIGN(Savepoint inner, Savepoint::Begin(db()));
      ASSERT_STATUS_OK(InsertRow(db(), 4));
      ASSERT_STATUS_OK(inner.Commit());
      EXPECT_EQ(inner.Commit().code(), absl::StatusCode::kFailedPrecondition);
    }
    ASSERT_STATUS_OK(kept.Commit());
  }
  EXPECT_EQ(sqlite3_get_autocommit(db()), 0);  // the transaction is still open
  ASSERT_STATUS_OK(transaction.Commit());
  EXPECT_EQ(CountRows(db()), 3);  // 1, 2 and 4
}

TEST_F(storage_InternalsTest, ARolledBackOuterSavepointUndoesItsCommittedInnerOnes) {
  ASSERT_OK_AND_ASSIGN(Transaction transaction, Transaction::Begin(db()));
  {
    ASSERT_OK_AND_ASSIGN(Savepoint outer, Savepoint::Begin(db()));
    ASSERT_OK_AND_ASSIGN(Savepoint inner, Savepoint::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 5));
    ASSERT_STATUS_OK(inner.Commit());
  }
  ASSERT_STATUS_OK(InsertRow(db(), 6));  // the transaction goes on after the rollback
  ASSERT_STATUS_OK(transaction.Commit());
  EXPECT_EQ(CountRows(db()), 1);
}

TEST_F(storage_InternalsTest, WriteScopeBeginsATransactionOrNestsASavepoint) {
  {
    ASSERT_OK_AND_ASSIGN(WriteScope outer, WriteScope::Begin(db()));
    EXPECT_EQ(sqlite3_get_autocommit(db()), 0);
    ASSERT_STATUS_OK(InsertRow(db(), 1));
    {
      ASSERT_OK_AND_ASSIGN(WriteScope failed, WriteScope::Begin(db()));
      ASSERT_STATUS_OK(InsertRow(db(), 2));
    }
    {
      ASSERT_OK_AND_ASSIGN(WriteScope nested, WriteScope::Begin(db()));
      ASSERT_STATUS_OK(InsertRow(db(), 3));
      ASSERT_STATUS_OK(nested.Commit());
    }
    EXPECT_EQ(sqlite3_get_autocommit(db()), 0);  // only the outer scope ends the transaction
    ASSERT_STATUS_OK(outer.Commit());
  }
  EXPECT_NE(sqlite3_get_autocommit(db()), 0);
  EXPECT_EQ(CountRows(db()), 2);  // 1 and 3
  {
    ASSERT_OK_AND_ASSIGN(WriteScope rolled_back, WriteScope::Begin(db()));
    ASSERT_STATUS_OK(InsertRow(db(), 4));
  }
  EXPECT_EQ(CountRows(db()), 2);
  EXPECT_NE(sqlite3_get_autocommit(db()), 0);
}

TEST_F(storage_InternalsTest, StatementErrorsNameWhatFailed) {
  const absl::StatusOr<Statement> bad = Statement::Prepare(db(), "SELEC 1", "probe the parser");
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("storage: probe the parser"));
  EXPECT_THAT(bad.status().message(), HasSubstr("syntax error"));

  const absl::StatusOr<Statement> two = Statement::Prepare(db(), "SELECT 1; SELECT 2", "two");
  EXPECT_EQ(two.status().code(), absl::StatusCode::kInternal);

  const absl::StatusOr<Statement> trailing = Statement::Prepare(db(), "SELECT 1; ", "trailing");
  EXPECT_TRUE(trailing.ok()) << trailing.status();
}

TEST_F(storage_InternalsTest, BindErrorIsReportedByStep) {
  ASSERT_OK_AND_ASSIGN(Statement insert,
                       Statement::Prepare(db(), "INSERT INTO t (x) VALUES (?1)", "insert"));
  insert.BindInt64(3, 1);  // there is no ?3
  const absl::Status status = insert.Run();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("bind parameter 3"));
  EXPECT_EQ(CountRows(db()), 0);
}

TEST_F(storage_InternalsTest, StatementRunsAgainAfterReset) {
  ASSERT_OK_AND_ASSIGN(Statement insert,
                       Statement::Prepare(db(), "INSERT INTO t (x) VALUES (?1)", "insert"));
  for (int64_t x = 1; x <= 3; ++x) {
    insert.BindInt64(1, x * 10);
    ASSERT_STATUS_OK(insert.Run());
    EXPECT_EQ(insert.LastInsertRowId(), x * 10);
    EXPECT_EQ(insert.Changes(), 1);
    insert.Reset();
  }
  EXPECT_EQ(CountRows(db()), 3);
}

TEST_F(storage_InternalsTest, TextAndBlobColumnsKeepEmbeddedZerosAndEmptiness) {
  const std::string bytes("a\0b\0\xff", 5);
  ASSERT_OK_AND_ASSIGN(Statement echo,
                       Statement::Prepare(db(), "SELECT ?1, ?2, ?3, ?4, ?5", "echo"));
  // A default std::string_view has a null data pointer; it must bind '' (not NULL), or a
  // query like "?1 = '' OR robot_id = ?1" silently matches nothing.
  echo.BindBlob(1, bytes)
      .BindBlob(2, std::string_view())
      .BindNull(3)
      .BindText(4, std::string_view())
      .BindText(5, bytes);
  ASSERT_OK_AND_ASSIGN(const bool row, echo.Step());
  ASSERT_TRUE(row);
  EXPECT_EQ(echo.ColumnBlob(0), bytes);
  EXPECT_EQ(echo.ColumnBlob(1), "");
  EXPECT_FALSE(echo.ColumnIsNull(1));
  EXPECT_TRUE(echo.ColumnIsNull(2));
  EXPECT_FALSE(echo.ColumnIsNull(3));
  EXPECT_EQ(echo.ColumnText(3), "");
  EXPECT_EQ(echo.ColumnText(4), bytes);
}

TEST(storage_PragmasTest, FileConnectionGetsWalForeignKeysAndNormalSync) {
  ScopedTempDir dir;
  Connection::Params params;
  params.path = dir.File("p.db");
  ASSERT_OK_AND_ASSIGN(std::unique_ptr<Connection> connection, Connection::Open(params));
  EXPECT_FALSE(connection->InMemory());
  ASSERT_STATUS_OK(ApplyConnectionPragmas(*connection));
  const auto pragma = [&](const char* sql) {
    absl::StatusOr<Statement> query = Statement::Prepare(connection->handle(), sql, sql);
    EXPECT_TRUE(query.ok());
    return query.ok() && query->Step().value_or(false) ? query->ColumnText(0) : std::string();
  };
  EXPECT_EQ(pragma("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(pragma("PRAGMA foreign_keys"), "1");
  EXPECT_EQ(pragma("PRAGMA synchronous"), "1");  // NORMAL

  auto memory = OpenMemory();
  ASSERT_NE(memory, nullptr);
  EXPECT_TRUE(memory->InMemory());
  EXPECT_TRUE(ApplyConnectionPragmas(*memory).ok());  // "memory" is the right answer there
}

TEST(storage_CodecTest, MatrixIsLittleEndianRowMajorAndBitExact) {
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Zero();
  matrix(0, 1) = 1.0;  // second double of the first row
  const std::string bytes = EncodeMatrix4d(matrix);
  ASSERT_EQ(bytes.size(), kEncodedMatrix4dBytes);
  EXPECT_EQ(bytes.substr(8, 8), std::string("\0\0\0\0\0\0\xf0\x3f", 8));  // 1.0 = 0x3ff0...
  EXPECT_EQ(bytes.substr(0, 8), std::string(8, '\0'));

  double nan_with_payload = 0.0;
  const uint64_t nan_bits = 0xfff0'0000'0000'0001ull;  // negative signalling NaN
  std::memcpy(&nan_with_payload, &nan_bits, sizeof(double));
  matrix << -0.0, 1.0 / 3.0, 5e-324, nan_with_payload,  //
      1e300, -1e-300, 2.5, 3.0,                         //
      std::numeric_limits<double>::infinity(), 0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0;
  const std::optional<Eigen::Matrix4d> decoded = DecodeMatrix4d(EncodeMatrix4d(matrix));
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(std::memcmp(decoded->data(), matrix.data(), sizeof(double) * 16), 0);
  EXPECT_FALSE(DecodeMatrix4d(bytes.substr(1)).has_value());
}

TEST(storage_CodecTest, InformationIsLittleEndianRowMajorAndBitExact) {
  Information6d information = Information6d::Zero();
  information(0, 1) = 1.0;  // second double of the first row
  information(5, 5) = -2.0;
  const std::string bytes = EncodeInformation6d(information);
  ASSERT_EQ(bytes.size(), kEncodedInformation6dBytes);
  ASSERT_EQ(bytes.size(), 288u);
  EXPECT_EQ(bytes.substr(8, 8), std::string("\0\0\0\0\0\0\xf0\x3f", 8));    // 1.0
  EXPECT_EQ(bytes.substr(280, 8), std::string("\0\0\0\0\0\0\x00\xc0", 8));  // -2.0

  double nan_with_payload = 0.0;
  const uint64_t nan_bits = 0x7ff8'0000'0bad'cafeull;
  std::memcpy(&nan_with_payload, &nan_bits, sizeof(double));
  for (int i = 0; i < 36; ++i) information(i / 6, i % 6) = 1.0 / (i + 1);
  information(1, 0) = -0.0;
  information(2, 2) = 5e-324;
  information(4, 1) = nan_with_payload;
  const std::optional<Information6d> decoded =
      DecodeInformation6d(EncodeInformation6d(information));
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(std::memcmp(decoded->data(), information.data(), sizeof(double) * 36), 0);
  EXPECT_FALSE(DecodeInformation6d(bytes.substr(0, 128)).has_value());
}

TEST(storage_CodecTest, DoubleBitsRoundTrip) {
  for (const double value :
       {-0.0, 0.0, 1.0 / 3.0, 5e-324, -1e308, std::numeric_limits<double>::quiet_NaN()}) {
    const double back = BitsToDouble(DoubleToBits(value));
    EXPECT_EQ(std::memcmp(&back, &value, sizeof(double)), 0) << value;
  }
}

}  // namespace
}  // namespace atlas::storage::internal
