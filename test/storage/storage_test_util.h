// Helpers shared by the storage tests: temporary directories, sample records, a raw SQLite
// handle for poking at the file behind AtlasDb's back, and the AtlasDbTest fixture that runs a
// test on each backend: SQLite on ":memory:" and on a temporary file, and PostgreSQL in a fresh
// database of the test binary's own server (test/pg).
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/storage/records.h"

#define STORAGE_TEST_CONCAT_INNER(a, b) a##b
#define STORAGE_TEST_CONCAT(a, b) STORAGE_TEST_CONCAT_INNER(a, b)

#define ASSERT_STATUS_OK(expr)                          \
  do {                                                  \
    const absl::Status assert_status_ = (expr);         \
    ASSERT_TRUE(assert_status_.ok()) << assert_status_; \
  } while (false)

#define ASSERT_OK_AND_ASSIGN(lhs, expr) \
  ASSERT_OK_AND_ASSIGN_IMPL(STORAGE_TEST_CONCAT(statusor_, __LINE__), lhs, expr)
#define ASSERT_OK_AND_ASSIGN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  ASSERT_TRUE(tmp.ok()) << tmp.status();          \
  lhs = std::move(tmp).value()

namespace atlas::storage::testing_util {

// A fresh directory under ::testing::TempDir(), removed with its contents when destroyed.
class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// A valid submap record (format bt, 5 cm, a small box, unknown pose hint).
SubmapRecord MakeSubmap(const std::string& submap_id, const std::string& robot_id,
                        int64_t uploaded_unix_ms = 0);

// An edge from -> to (x offset 1.5 m, accepted, created at 1000 ms, versions 0 = latest).
EdgeRecord MakeEdge(const std::string& from, const std::string& to,
                    const std::string& method = "align/test");

// `size` deterministic pseudo-random bytes (every byte value occurs, zeros included).
std::string PatternedBytes(size_t size, uint32_t seed);

// AtlasDb::Open on a file, waiting up to 10 s for another connection's lock.
absl::StatusOr<std::unique_ptr<AtlasDb>> OpenFile(const std::string& path);

// A second, plain SQLite connection to a database file (closed on destruction).
class RawDb {
 public:
  explicit RawDb(const std::string& path);
  ~RawDb();
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  bool ok() const { return db_ != nullptr; }
  // Runs fixed SQL; returns "" on success, SQLite's message otherwise.
  std::string Exec(const std::string& sql);
  // First column of the first row as text ("<no row>" / "<error: ...>" otherwise).
  std::string QueryText(const std::string& sql);
  int64_t QueryInt(const std::string& sql);

 private:
  sqlite3* db_ = nullptr;
};

enum class Backend { kMemory, kFile, kPostgres };
// Readable parameter values in test output.
void PrintTo(Backend backend, std::ostream* out);

// Opens a fresh AtlasDb per test: on ":memory:", on a file in a fresh temporary directory, or in
// a fresh PostgreSQL database (the test fails when no PostgreSQL server can be started).
class AtlasDbTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override;
  AtlasDb& db() { return *db_; }
  // Stores a version of `submap_id` with a small blob; fails the test on error.
  AtlasDb::Inserted Insert(const std::string& submap_id, const std::string& robot_id,
                           bool queue_job = false, int64_t uploaded_unix_ms = 0);
  // Stores MakeEdge(from, to, method); returns its id (0 and a test failure on error).
  int64_t AddEdge(const std::string& from, const std::string& to,
                  const std::string& method = "align/test");

  ScopedTempDir temp_dir_;
  std::unique_ptr<AtlasDb> db_;
};

std::string BackendName(const ::testing::TestParamInfo<Backend>& info);

}  // namespace atlas::storage::testing_util

// Runs every TEST_P of `suite` on every backend (test names end in /Memory, /File, /Postgres).
#define STORAGE_INSTANTIATE_ALL_BACKENDS(suite)                                                   \
  INSTANTIATE_TEST_SUITE_P(storage, suite,                                                        \
                           ::testing::Values(::atlas::storage::testing_util::Backend::kMemory,    \
                                             ::atlas::storage::testing_util::Backend::kFile,      \
                                             ::atlas::storage::testing_util::Backend::kPostgres), \
                           ::atlas::storage::testing_util::BackendName)
