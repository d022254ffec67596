// What only the PostgreSQL backend has: URLs without passwords, its schema table, chunked blobs,
// writers of several connections serialised, and a connection that comes back after the server
// dropped it. The behaviour both backends share is tested by the suites run on every backend.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "pg_test_server.h"
#include "storage_test_util.h"

namespace atlas::storage {
namespace {

using test_pg::PgTestServer;
using ::testing::HasSubstr;
using testing_util::MakeSubmap;
using testing_util::PatternedBytes;

class PostgresBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<PgTestServer*> server = PgTestServer::Shared();
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *server;
    ASSERT_OK_AND_ASSIGN(url_, server_->CreateDatabase());
  }

  std::unique_ptr<AtlasDb> Open() {
    absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(AtlasDb::Params{url_});
    EXPECT_TRUE(db.ok()) << db.status();
    return db.ok() ? std::move(db).value() : nullptr;
  }

  std::string Query(const std::string& sql) {
    absl::StatusOr<std::string> answer = PgTestServer::Query(url_, sql);
    EXPECT_TRUE(answer.ok()) << answer.status();
    return answer.ok() ? *answer : std::string();
  }

  PgTestServer* server_ = nullptr;
  std::string url_;
};

TEST(PostgresUrlTest, APasswordInTheUrlIsRefusedSayingWhereItBelongs) {
  for (const std::string url : {"postgresql://atlas:secret@localhost:5432/atlas",
                                "postgresql://atlas@localhost:5432/atlas?password=secret",
                                "postgres://atlas@localhost/atlas?sslpassword=secret"}) {
    const absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(AtlasDb::Params{url});
    ASSERT_FALSE(db.ok()) << url;
    EXPECT_EQ(db.status().code(), absl::StatusCode::kInvalidArgument) << url;
    EXPECT_THAT(db.status().message(), HasSubstr("PGPASSWORD")) << url;
    EXPECT_THAT(std::string(db.status().message()), ::testing::Not(HasSubstr("secret"))) << url;
  }
}

TEST(PostgresUrlTest, OnlyPostgresSchemesSelectPostgres) {
  EXPECT_TRUE(AtlasDb::IsPostgresUrl("postgresql://a@h:1/d"));
  EXPECT_TRUE(AtlasDb::IsPostgresUrl("postgres://a@h/d"));
  EXPECT_FALSE(AtlasDb::IsPostgresUrl("atlas.db"));
  EXPECT_FALSE(AtlasDb::IsPostgresUrl("/var/lib/postgresql/atlas.db"));
  EXPECT_FALSE(AtlasDb::IsPostgresUrl(":memory:"));
}

TEST_F(PostgresBackendTest, AnUnreachableServerIsUnavailable) {
  const std::string missing = "postgresql://atlas@%2Fnonexistent-socket-dir:5432/atlas";
  const absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(AtlasDb::Params{missing});
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kUnavailable) << db.status();
  EXPECT_THAT(db.status().message(), HasSubstr("connect to the PostgreSQL atlas"));
}

TEST_F(PostgresBackendTest, OpenCreatesTheSchemaOnceAndReopeningKeepsTheData) {
  {
    std::unique_ptr<AtlasDb> db = Open();
    ASSERT_NE(db, nullptr);
    EXPECT_EQ(db->SchemaVersion(), AtlasDb::kSchemaVersion);
    ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "tree", true).status());
  }
  EXPECT_EQ(Query("SELECT version FROM atlas_schema"), std::to_string(AtlasDb::kSchemaVersion));
  std::unique_ptr<AtlasDb> again = Open();
  ASSERT_NE(again, nullptr);
  ASSERT_OK_AND_ASSIGN(const std::string blob, again->GetSubmapBlob("a"));
  EXPECT_EQ(blob, "tree");
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, again->CountAll());
  EXPECT_EQ(counts.versions, 1u);
  EXPECT_EQ(counts.jobs_queued, 1u);
}

TEST_F(PostgresBackendTest, ANewerSchemaIsRefusedAndLeftAlone) {
  ASSERT_NE(Open(), nullptr);
  Query("UPDATE atlas_schema SET version = 99");
  const absl::StatusOr<std::unique_ptr<AtlasDb>> db = AtlasDb::Open(AtlasDb::Params{url_});
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(db.status().message(), HasSubstr("schema version 99 is newer"));
  EXPECT_EQ(Query("SELECT version FROM atlas_schema"), "99");
}

TEST_F(PostgresBackendTest, ABlobIsStoredInChunksOfOneMebibyteAndReadBackWhole) {
  std::unique_ptr<AtlasDb> db = Open();
  ASSERT_NE(db, nullptr);
  const std::string blob = PatternedBytes((5u << 19) + 7, 11);  // 2.5 MiB + 7 bytes
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Inserted inserted,
                       db->InsertSubmapVersion(MakeSubmap("big", "r1"), blob, false));
  EXPECT_EQ(inserted.submap.byte_size, blob.size());
  EXPECT_EQ(Query("SELECT COUNT(*) FROM submap_blob_chunks WHERE submap_id = 'big'"), "3");
  EXPECT_EQ(Query("SELECT MAX(length(bytes)) FROM submap_blob_chunks"), "1048576");
  ASSERT_OK_AND_ASSIGN(const std::string read, db->GetSubmapBlob("big", 1));
  EXPECT_TRUE(read == blob) << "read " << read.size() << " bytes of " << blob.size();
  ASSERT_OK_AND_ASSIGN(const uint64_t stored, db->StoredBlobBytes());
  EXPECT_EQ(stored, blob.size());
}

TEST_F(PostgresBackendTest, AMissingChunkIsDataLossNotAShortBlob) {
  std::unique_ptr<AtlasDb> db = Open();
  ASSERT_NE(db, nullptr);
  const std::string blob = PatternedBytes((3u << 20), 5);
  ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("big", "r1"), blob, false).status());
  Query("DELETE FROM submap_blob_chunks WHERE chunk_index = 1");
  const absl::StatusOr<std::string> read = db->GetSubmapBlob("big");
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(read.status().message(), HasSubstr("chunk 1 is missing"));
}

TEST_F(PostgresBackendTest, WritersOnSeveralConnectionsGetDistinctVersions) {
  constexpr int kWriters = 3;
  constexpr int kUploadsEach = 15;
  std::vector<std::unique_ptr<AtlasDb>> connections;
  for (int i = 0; i < kWriters; ++i) {
    connections.push_back(Open());
    ASSERT_NE(connections.back(), nullptr);
  }
  std::vector<std::vector<uint32_t>> versions(kWriters);
  std::vector<std::thread> writers;
  for (int i = 0; i < kWriters; ++i) {
    writers.emplace_back([&, i] {
      for (int upload = 0; upload < kUploadsEach; ++upload) {
        const absl::StatusOr<AtlasDb::Inserted> inserted =
            connections[i]->InsertSubmapVersion(MakeSubmap("shared", "r1"), "t", true);
        if (inserted.ok()) versions[i].push_back(inserted->submap.version);
      }
    });
  }
  for (std::thread& writer : writers) writer.join();
  std::vector<uint32_t> all;
  for (const std::vector<uint32_t>& mine : versions) {
    EXPECT_EQ(mine.size(), static_cast<size_t>(kUploadsEach));
    all.insert(all.end(), mine.begin(), mine.end());
  }
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], i + 1);
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, connections[0]->CountAll());
  EXPECT_EQ(counts.versions, static_cast<uint64_t>(kWriters * kUploadsEach));
  EXPECT_EQ(counts.jobs_queued, static_cast<uint64_t>(kWriters * kUploadsEach));
}

TEST_F(PostgresBackendTest, AConnectionDroppedByTheServerIsUnavailableOnceThenComesBack) {
  std::unique_ptr<AtlasDb> db = Open();
  ASSERT_NE(db, nullptr);
  ASSERT_STATUS_OK(db->InsertSubmapVersion(MakeSubmap("a", "r1"), "tree", false).status());
  Query(
      "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = "
      "current_database() AND pid <> pg_backend_pid()");
  const absl::StatusOr<SubmapRecord> lost = db->GetSubmap("a");
  if (!lost.ok()) {
    EXPECT_EQ(lost.status().code(), absl::StatusCode::kUnavailable) << lost.status();
  }
  ASSERT_OK_AND_ASSIGN(const SubmapRecord back, db->GetSubmap("a"));
  EXPECT_EQ(back.submap_id, "a");
}

TEST_F(PostgresBackendTest, OneExclusiveConnectionAtATimeOthersStillWork) {
  AtlasDb::Params exclusive;
  exclusive.path = url_;
  exclusive.serving = AtlasDb::Params::Serving::kExclusive;
  absl::StatusOr<std::unique_ptr<AtlasDb>> first = AtlasDb::Open(exclusive);
  ASSERT_TRUE(first.ok()) << first.status();
  const absl::StatusOr<std::unique_ptr<AtlasDb>> second = AtlasDb::Open(exclusive);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(second.status().message(), HasSubstr("served by another atlasd"));
  std::unique_ptr<AtlasDb> tool = Open();  // not exclusive: reads and writes beside it
  ASSERT_NE(tool, nullptr);
  ASSERT_STATUS_OK(tool->InsertSubmapVersion(MakeSubmap("a", "r1"), "tree", false).status());
  first->reset();  // closing the connection releases the database
  EXPECT_TRUE(AtlasDb::Open(exclusive).ok());
}

TEST_F(PostgresBackendTest, TextWithANulByteIsRefusedNotCut) {
  std::unique_ptr<AtlasDb> db = Open();
  ASSERT_NE(db, nullptr);
  const absl::StatusOr<AtlasDb::Inserted> inserted =
      db->InsertSubmapVersion(MakeSubmap(std::string("a\0b", 3), "r1"), "tree", false);
  ASSERT_FALSE(inserted.ok());
  EXPECT_EQ(inserted.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(inserted.status().message(), HasSubstr("NUL"));
  ASSERT_OK_AND_ASSIGN(const AtlasDb::Counts counts, db->CountAll());
  EXPECT_EQ(counts.versions, 0u);
}

}  // namespace
}  // namespace atlas::storage
