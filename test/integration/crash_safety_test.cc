// Crash safety of the real atlasd, on SQLite and on PostgreSQL: a robot client uploads real
// submaps while atlasd is killed with SIGKILL at a pseudo-random moment, then restarted on the
// same atlas, ten times over. After every kill the store passes its own consistency checks
// (SQLite's integrity and foreign-key checks; on PostgreSQL every stored version's chunks whole)
// and holds only whole uploads (byte-identical to what was sent, each with its job); after every
// restart each acknowledged upload is served byte-identical; at the end every job, re-queued by
// the restarts (on PostgreSQL: taken over by the restarted node once the killed node's lease ran
// out), has finished.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <atomic>
#include <iostream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "atlas/client/atlas_client.h"
#include "atlas/storage/atlas_db.h"
#include "atlas_backend.h"
#include "atlasd_process.h"
#include "pg_test_server.h"

namespace atlas::integration {
namespace {

constexpr int kRounds = 10;
constexpr uint32_t kSeed = 20261214;  // fixed: a failing kill moment can be replayed
constexpr auto kWait = std::chrono::seconds(60);

struct MapFile {
  std::string bytes;
  v1::OctreeFormat format = v1::OCTREE_FORMAT_BT;
};

// One upload attempt, recorded before it is sent.
struct Attempt {
  std::string submap_id;
  std::string robot_id;
  const MapFile* map = nullptr;
  bool acknowledged = false;
  uint64_t job_id = 0;
};

class UploadLog {
 public:
  void Add(Attempt attempt) {
    std::lock_guard<std::mutex> lock(mutex_);
    attempts_.push_back(std::move(attempt));
  }
  void Acknowledge(const std::string& submap_id, uint64_t job_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Attempt& attempt : attempts_) {
      if (attempt.submap_id != submap_id) continue;
      attempt.acknowledged = true;
      attempt.job_id = job_id;
    }
  }
  std::vector<Attempt> Snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return attempts_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Attempt> attempts_;
};

// Mostly odometry hints, whose jobs only link; now and then an unknown pose, whose job aligns.
void SetHint(int round, int k, v1::PoseHint* hint) {
  if (k == 0 && round % 3 == 0) {
    hint->mutable_unknown();
    return;
  }
  const double translation[3] = {30.0 * k, 30.0 * round, 0.0};
  v1::Matrix4* m = hint->mutable_odometry()->mutable_t_odom_submap();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      m->add_m(col == 3 && row < 3 ? translation[row] : (row == col ? 1.0 : 0.0));
    }
  }
}

const Attempt* FindAttempt(const std::vector<Attempt>& attempts, const std::string& submap_id) {
  for (const Attempt& attempt : attempts) {
    if (attempt.submap_id == submap_id) return &attempt;
  }
  return nullptr;
}

std::string OnlyRow(sqlite3* db, const char* pragma) {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, pragma, -1, &statement, nullptr) != SQLITE_OK) {
    return absl::StrCat("cannot prepare: ", sqlite3_errmsg(db));
  }
  std::string rows;
  while (sqlite3_step(statement) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(statement, 0);
    absl::StrAppend(&rows, rows.empty() ? "" : "; ",
                    text ? reinterpret_cast<const char*>(text) : "");
  }
  sqlite3_finalize(statement);
  return rows;
}

class CrashSafetyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("atlasd_crash");
    ASSERT_FALSE(dir_.empty());
    absl::StatusOr<std::string> db = FreshAtlas(backend_, dir_, "atlas");
    ASSERT_TRUE(db.ok()) << db.status();
    db_ = *db;
    const std::string data = ATLAS_TEST_DATA_DIR;
    for (const char* name : {"geb079.bt", "fr_078_tidyup.bt", "fr_079.bt"}) {
      maps_.push_back({ReadWholeFile(data + "/" + name), v1::OCTREE_FORMAT_BT});
    }
    maps_.push_back({ReadWholeFile(data + "/fr_079_t1/scene.ot"), v1::OCTREE_FORMAT_OT});
    for (const MapFile& map : maps_) ASSERT_FALSE(map.bytes.empty());
  }
  void TearDown() override {
    if (atlasd_.pid > 0) StopAtlasd(atlasd_, SIGKILL, std::chrono::seconds(10));
    RemoveUnlessFailed(dir_);
  }

  void Start(int round) {
    // The jobs only have to end (done or failed): at most two pairs per job keep the whole-map
    // full searches short enough to all end within the final wait on a busy machine.
    std::vector<std::string> flags = NodeFlags(backend_, db_, 1);
    flags.insert(flags.end(), {"--log-level", "warn", "--align-max-candidates", "2"});
    atlasd_ = SpawnAtlasd(ATLASD_PATH, flags, absl::StrCat(dir_, "/atlasd", round), kWait);
    ASSERT_FALSE(atlasd_.address.empty()) << ReadWholeFile(atlasd_.stderr_path);
  }

  client::AtlasClient Client() const {
    client::AtlasClientParams params;
    params.target = atlasd_.address;
    params.rpc_timeout_seconds = 60.0;
    return client::AtlasClient(params);
  }

  // Uploads one submap after another until `stop` is set; any failure before that is recorded.
  void UploadUntilKilled(int round, const std::atomic<bool>& stop) {
    client::AtlasClient client = Client();
    for (int k = 0; !stop; ++k) {
      Attempt attempt;
      attempt.submap_id = absl::StrCat("r", round, "-s", k);
      attempt.robot_id = absl::StrCat("robot", k % 2);
      attempt.map = &maps_[(round + k) % maps_.size()];
      log_.Add(attempt);
      v1::UploadHeader header;
      header.set_robot_id(attempt.robot_id);
      header.set_submap_id(attempt.submap_id);
      header.set_format(attempt.map->format);
      header.set_total_bytes(attempt.map->bytes.size());
      SetHint(round, k, header.mutable_pose());
      std::istringstream bytes(attempt.map->bytes);
      auto response = client.UploadSubmap(header, bytes);
      if (response.ok()) {
        log_.Acknowledge(attempt.submap_id, response->job_id());
        continue;
      }
      if (!stop) {
        std::lock_guard<std::mutex> lock(errors_mutex_);
        errors_.push_back(response.status().ToString());
      }
      return;
    }
  }

  int Acknowledged() const {
    int count = 0;
    for (const Attempt& attempt : log_.Snapshot()) count += attempt.acknowledged;
    return count;
  }

  bool WaitForAcknowledgements(int count) const {
    const auto deadline = std::chrono::steady_clock::now() + kWait;
    while (Acknowledged() < count && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return Acknowledged() >= count;
  }

  // The store as SIGKILL left it: consistent by its own checks.
  void ExpectStoreChecksPass() {
    if (backend_ == Backend::kPostgres) {
      // Foreign keys hold on PostgreSQL by construction; a version whose chunks do not add up
      // to its size (or skip an index) would be half stored.
      auto broken = test_pg::PgTestServer::Query(
          db_,
          "SELECT count(*) FROM submaps s WHERE s.byte_size <> (SELECT coalesce(sum(length("
          "c.bytes)), 0) FROM submap_blob_chunks c WHERE c.submap_id = s.submap_id AND c.version "
          "= s.version) OR (SELECT count(*) FROM submap_blob_chunks c WHERE c.submap_id = "
          "s.submap_id AND c.version = s.version) <> (SELECT coalesce(max(chunk_index) + 1, 0) "
          "FROM submap_blob_chunks c WHERE c.submap_id = s.submap_id AND c.version = s.version)");
      ASSERT_TRUE(broken.ok()) << broken.status();
      EXPECT_EQ(*broken, "0") << "submap versions with missing or extra chunks";
      return;
    }
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open_v2(db_.c_str(), &raw, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
    EXPECT_EQ(OnlyRow(raw, "PRAGMA integrity_check"), "ok");
    EXPECT_EQ(OnlyRow(raw, "PRAGMA foreign_key_check"), "");
    sqlite3_close(raw);
  }

  // The store as SIGKILL left it: consistent, and holding only whole uploads with their jobs.
  void ExpectStoreConsistent() {
    ASSERT_NO_FATAL_FAILURE(ExpectStoreChecksPass());
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{db_});
    ASSERT_TRUE(db.ok()) << db.status();
    auto submaps = (*db)->ListLatestSubmaps();
    ASSERT_TRUE(submaps.ok()) << submaps.status();
    auto jobs = (*db)->ListJobs(false);
    ASSERT_TRUE(jobs.ok()) << jobs.status();
    const std::vector<Attempt> attempts = log_.Snapshot();
    for (const storage::SubmapRecord& submap : *submaps) {
      const Attempt* attempt = FindAttempt(attempts, submap.submap_id);
      ASSERT_NE(attempt, nullptr) << "stored submap never sent: " << submap.submap_id;
      auto blob = (*db)->GetSubmapBlob(submap.submap_id, submap.version);
      ASSERT_TRUE(blob.ok()) << blob.status();
      EXPECT_TRUE(*blob == attempt->map->bytes) << submap.submap_id << " stored half or changed";
      bool has_job = false;
      for (const storage::JobRecord& job : *jobs) has_job |= job.submap_id == submap.submap_id;
      EXPECT_TRUE(has_job) << submap.submap_id << " stored without its job";
    }
    for (const Attempt& attempt : attempts) {
      if (!attempt.acknowledged) continue;
      bool stored = false;
      for (const auto& submap : *submaps) stored |= submap.submap_id == attempt.submap_id;
      EXPECT_TRUE(stored) << "acknowledged upload lost: " << attempt.submap_id;
    }
  }

  // Every acknowledged upload is served byte-identical by the restarted atlasd.
  void ExpectAcknowledgedServed() {
    client::AtlasClient client = Client();
    for (const Attempt& attempt : log_.Snapshot()) {
      if (!attempt.acknowledged) continue;
      std::ostringstream bytes;
      auto info = client.GetSubmap(attempt.submap_id, 0, bytes);
      ASSERT_TRUE(info.ok()) << attempt.submap_id << ": " << info.status();
      EXPECT_TRUE(bytes.str() == attempt.map->bytes) << attempt.submap_id << " served changed";
    }
  }

  // Polls (bounded) until no job is queued or running; then every job must be done or failed.
  // The bound only stops a broken server: a busy machine needs minutes for the jobs.
  void ExpectJobsFinish() {
    client::AtlasClient client = Client();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
    while (std::chrono::steady_clock::now() < deadline) {
      auto active = client.ListJobs(true);
      ASSERT_TRUE(active.ok()) << active.status();
      if (active->empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    auto jobs = client.ListJobs(false);
    ASSERT_TRUE(jobs.ok()) << jobs.status();
    for (const v1::Job& job : *jobs) {
      EXPECT_TRUE(job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED)
          << "job " << job.job_id() << " of " << job.submap_id() << " never finished";
    }
    for (const Attempt& attempt : log_.Snapshot()) {
      if (attempt.job_id == 0) continue;
      bool listed = false;
      for (const v1::Job& job : *jobs) listed |= job.job_id() == attempt.job_id;
      EXPECT_TRUE(listed) << "job " << attempt.job_id << " of " << attempt.submap_id << " lost";
    }
  }

  // kRounds rounds of uploads cut short by SIGKILL and a restart, then the final checks.
  void KillAndRestartRounds() {
    std::mt19937 random(kSeed);
    std::uniform_int_distribution<int> kill_after_ms(0, 1500);
    for (int round = 0; round < kRounds; ++round) {
      ASSERT_NO_FATAL_FAILURE(Start(round));
      ASSERT_NO_FATAL_FAILURE(ExpectAcknowledgedServed());
      const int round_start = Acknowledged();
      std::atomic<bool> stop{false};
      std::thread robot([&] { UploadUntilKilled(round, stop); });
      // Killed at a random moment after the round's first acknowledgement, so that every round
      // adds to what must survive whatever the machine's speed.
      const bool progressed = WaitForAcknowledgements(round_start + 1);
      const int delay_ms = kill_after_ms(random);
      if (progressed) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      stop = true;
      StopAtlasd(atlasd_, SIGKILL, std::chrono::seconds(10));
      robot.join();
      ASSERT_TRUE(progressed) << "round " << round << ": no upload acknowledged within "
                              << kWait.count() << " s";
      SCOPED_TRACE(absl::StrCat("round ", round, ", killed after ", delay_ms, " ms"));
      ASSERT_NO_FATAL_FAILURE(ExpectStoreConsistent());
    }
    ASSERT_NO_FATAL_FAILURE(Start(kRounds));
    ASSERT_NO_FATAL_FAILURE(ExpectAcknowledgedServed());
    ASSERT_NO_FATAL_FAILURE(ExpectJobsFinish());
    EXPECT_TRUE(errors_.empty()) << "upload failed while atlasd ran: " << errors_.front();

    const int acknowledged = Acknowledged();
    std::cout << "[ crash    ] " << acknowledged << " of " << log_.Snapshot().size()
              << " uploads acknowledged across " << kRounds << " SIGKILLs\n";
    EXPECT_GE(acknowledged, kRounds);
    EXPECT_TRUE(StopAtlasd(atlasd_, SIGTERM, kWait).has_value());
  }

  Backend backend_ = Backend::kSqlite;
  std::string dir_;
  std::string db_;  // the SQLite file or the PostgreSQL URL
  std::vector<MapFile> maps_;
  AtlasdProcess atlasd_;
  UploadLog log_;
  std::mutex errors_mutex_;
  std::vector<std::string> errors_;
};

TEST_F(CrashSafetyTest, AcknowledgedUploadsSurviveSigkillAndRestart) { KillAndRestartRounds(); }

// The same on PostgreSQL: a new node per restart, the killed nodes' jobs taken over.
class CrashSafetyPostgresTest : public CrashSafetyTest {
 protected:
  CrashSafetyPostgresTest() { backend_ = Backend::kPostgres; }
};

TEST_F(CrashSafetyPostgresTest, AcknowledgedUploadsSurviveSigkillAndRestart) {
  KillAndRestartRounds();
}

}  // namespace
}  // namespace atlas::integration
