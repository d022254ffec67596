#include "atlas_backend.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <iostream>

#include "pg_test_server.h"

namespace atlas::integration {

std::string BackendName(Backend backend) {
  return backend == Backend::kPostgres ? "PostgreSQL" : "SQLite";
}

absl::StatusOr<std::string> FreshAtlas(Backend backend, const std::string& dir,
                                       const std::string& name) {
  if (backend == Backend::kSqlite) return dir + "/" + name + ".db";
  absl::StatusOr<test_pg::PgTestServer*> server = test_pg::PgTestServer::Shared();
  if (!server.ok()) return server.status();
  return (*server)->CreateDatabase();
}

std::vector<std::string> ShortLeaseFlags() {
  return {"--job-lease-seconds", "2", "--job-lease-renew-seconds", "0.5"};
}

std::vector<std::string> NodeFlags(Backend backend, const std::string& db, int workers) {
  std::vector<std::string> flags = {"--db",        db,          "--listen",
                                    "127.0.0.1:0", "--workers", std::to_string(workers)};
  if (backend == Backend::kPostgres) {
    for (std::string& flag : ShortLeaseFlags()) flags.push_back(std::move(flag));
  }
  return flags;
}

std::string MakeTempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) return {};
  return pattern;
}

void RemoveUnlessFailed(const std::string& dir) {
  if (dir.empty()) return;
  if (::testing::Test::HasFailure()) {
    std::cout << "[ logs     ] atlasd logs kept in " << dir << "\n";
    return;
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

}  // namespace atlas::integration
