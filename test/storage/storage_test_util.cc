#include "storage_test_util.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "pg_test_server.h"

namespace atlas::storage::testing_util {

ScopedTempDir::ScopedTempDir() {
  std::string pattern = ::testing::TempDir() + "atlas_storage_XXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const char* made = mkdtemp(buffer.data());
  EXPECT_NE(made, nullptr) << "mkdtemp " << pattern;
  path_ = made != nullptr ? std::string(made) : std::string();
}

ScopedTempDir::~ScopedTempDir() {
  if (path_.empty()) return;
  std::error_code error;
  std::filesystem::remove_all(path_, error);
}

SubmapRecord MakeSubmap(const std::string& submap_id, const std::string& robot_id,
                        int64_t uploaded_unix_ms) {
  SubmapRecord submap;
  submap.submap_id = submap_id;
  submap.robot_id = robot_id;
  submap.format = OctreeFileFormat::kBt;
  submap.resolution = 0.05;
  submap.node_count = 1234;
  submap.bounding_box.min = Eigen::Vector3d(-1.0, -2.0, -0.5);
  submap.bounding_box.max = Eigen::Vector3d(4.0, 3.0, 2.5);
  submap.uploaded_unix_ms = uploaded_unix_ms;
  return submap;
}

EdgeRecord MakeEdge(const std::string& from, const std::string& to, const std::string& method) {
  EdgeRecord edge;
  edge.from_submap_id = from;
  edge.to_submap_id = to;
  edge.method = method;
  edge.T_from_to(0, 3) = 1.5;
  edge.created_unix_ms = 1000;
  return edge;
}

std::string PatternedBytes(size_t size, uint32_t seed) {
  std::string bytes(size, '\0');
  uint32_t state = seed * 2654435761u + 1u;
  for (size_t i = 0; i < size; ++i) {
    state = state * 1664525u + 1013904223u;  // LCG; the top byte is well mixed
    bytes[i] = static_cast<char>(state >> 24);
  }
  return bytes;
}

absl::StatusOr<std::unique_ptr<AtlasDb>> OpenFile(const std::string& path) {
  AtlasDb::Params params;
  params.path = path;
  params.busy_timeout_ms = 10000;
  return AtlasDb::Open(params);
}

RawDb::RawDb(const std::string& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    return;
  }
  sqlite3_busy_timeout(db_, 5000);
}

RawDb::~RawDb() { sqlite3_close_v2(db_); }

std::string RawDb::Exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) == SQLITE_OK) return "";
  std::string message = error != nullptr ? error : "unknown error";
  sqlite3_free(error);
  return message;
}

std::string RawDb::QueryText(const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    return std::string("<error: ") + sqlite3_errmsg(db_) + ">";
  }
  std::string answer = "<no row>";
  const int rc = sqlite3_step(stmt);
  if (rc == SQLITE_ROW) {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    answer = text != nullptr ? text : "<null>";
  } else if (rc != SQLITE_DONE) {
    answer = std::string("<error: ") + sqlite3_errmsg(db_) + ">";
  }
  sqlite3_finalize(stmt);
  return answer;
}

int64_t RawDb::QueryInt(const std::string& sql) {
  return std::strtoll(QueryText(sql).c_str(), nullptr, 10);
}

void AtlasDbTest::SetUp() {
  AtlasDb::Params params;
  if (GetParam() == Backend::kPostgres) {
    absl::StatusOr<test_pg::PgTestServer*> server = test_pg::PgTestServer::Shared();
    ASSERT_TRUE(server.ok()) << server.status();
    absl::StatusOr<std::string> url = (*server)->CreateDatabase();
    ASSERT_TRUE(url.ok()) << url.status();
    params.path = *url;
  } else {
    params.path = GetParam() == Backend::kMemory ? ":memory:" : temp_dir_.File("atlas.db");
  }
  absl::StatusOr<std::unique_ptr<AtlasDb>> opened = AtlasDb::Open(params);
  ASSERT_TRUE(opened.ok()) << opened.status();
  db_ = std::move(opened).value();
}

AtlasDb::Inserted AtlasDbTest::Insert(const std::string& submap_id, const std::string& robot_id,
                                      bool queue_job, int64_t uploaded_unix_ms) {
  absl::StatusOr<AtlasDb::Inserted> inserted = db_->InsertSubmapVersion(
      MakeSubmap(submap_id, robot_id, uploaded_unix_ms), "octree:" + submap_id, queue_job);
  EXPECT_TRUE(inserted.ok()) << inserted.status();
  return inserted.ok() ? *inserted : AtlasDb::Inserted{};
}

int64_t AtlasDbTest::AddEdge(const std::string& from, const std::string& to,
                             const std::string& method) {
  const absl::StatusOr<EdgeRecord> stored = db_->InsertEdge(MakeEdge(from, to, method));
  EXPECT_TRUE(stored.ok()) << stored.status();
  return stored.ok() ? stored->edge_id : 0;
}

namespace {

const char* Name(Backend backend) {
  switch (backend) {
    case Backend::kMemory:
      return "Memory";
    case Backend::kFile:
      return "File";
    case Backend::kPostgres:
      return "Postgres";
  }
  return "Unknown";
}

}  // namespace

void PrintTo(Backend backend, std::ostream* out) { *out << Name(backend); }

std::string BackendName(const ::testing::TestParamInfo<Backend>& info) { return Name(info.param); }

}  // namespace atlas::storage::testing_util
