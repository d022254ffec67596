// PgAtlasDb: the atlasd nodes sharing the atlas, their job leases, and the notices that tell a
// node what other nodes changed. Lease statements run on their own (no atlas write lock): they
// touch job rows only, and row locks (FOR UPDATE SKIP LOCKED in the takeover) keep two nodes
// from taking one job, without waiting behind a long upload.
#include <algorithm>
#include <cstdlib>
#include <optional>
#include <utility>

#include "clock.h"
#include "pg_atlas_db.h"
#include "record_rows.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

constexpr const char* kJobChannel = "atlas_jobs";

// "job_id owner_node" as the jobs trigger announces it; nullopt when malformed.
std::optional<AtlasDb::JobChange> ParseJobChange(const std::string& payload) {
  const size_t space = payload.find(' ');
  if (space == std::string::npos || space == 0) return std::nullopt;
  char* end = nullptr;
  const unsigned long long id = std::strtoull(payload.c_str(), &end, 10);
  if (end != payload.c_str() + space) return std::nullopt;
  return AtlasDb::JobChange{static_cast<uint64_t>(id), payload.substr(space + 1)};
}

}  // namespace

absl::Status PgAtlasDb::CheckNode(std::string_view what) const {
  if (!node_.id.empty()) return absl::OkStatus();
  return absl::FailedPreconditionError(
      Cat("storage: ", what, ": this connection works for no atlasd node (Params::node_id)"));
}

absl::Status PgAtlasDb::RegisterNode(const NodeRecord& node) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("register node"));
  const int64_t now_ms = NowUnixMs();
  PgArgs args;
  args.Text(node_.id)
      .Text(node.host)
      .Int(node.pid)
      .Text(node.address)
      .Int(node.started_unix_ms != 0 ? node.started_unix_ms : now_ms)
      .Int(now_ms);
  return pg()
      .Exec(
          "INSERT INTO nodes (node_id, host, pid, address, started_ms, heartbeat_ms) "
          "VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT (node_id) DO UPDATE SET "
          "host = EXCLUDED.host, pid = EXCLUDED.pid, address = EXCLUDED.address, "
          "started_ms = EXCLUDED.started_ms, heartbeat_ms = EXCLUDED.heartbeat_ms",
          args, Cat("register node '", node_.id, "'"))
      .status();
}

absl::StatusOr<std::vector<NodeRecord>> PgAtlasDb::ListNodes() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult rows, pg().Exec("SELECT node_id, host, pid, address, started_ms, heartbeat_ms "
                               "FROM nodes ORDER BY started_ms, node_id COLLATE \"C\"",
                               PgArgs(), "list nodes"));
  std::vector<NodeRecord> nodes;
  for (int row = 0; row < rows.rows(); ++row) nodes.push_back(ReadNodeRow(rows.Row(row)));
  return nodes;
}

absl::StatusOr<uint32_t> PgAtlasDb::RenewLeases(int64_t forget_after_ms) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("renew leases"));
  const int64_t now_ms = NowUnixMs();
  PgArgs heartbeat;
  heartbeat.Text(node_.id).Int(now_ms);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult beat, pg().Exec("UPDATE nodes SET heartbeat_ms = $2 WHERE node_id = $1", heartbeat,
                               Cat("heartbeat of node '", node_.id, "'")));
  if (beat.Changes() == 0) {
    return absl::NotFoundError(Cat("storage: renew leases: node '", node_.id,
                                   "' is not registered (it was silent too long)"));
  }
  PgArgs leases;
  leases.Text(node_.id)
      .Int(now_ms + node_.lease_ms)
      .Int(static_cast<int>(JobState::kQueued))
      .Int(static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult renewed,
      pg().Exec("UPDATE jobs SET lease_expiry_ms = $2 WHERE owner_node = $1 AND state IN "
                "($3::integer, $4::integer)",
                leases, Cat("renew the job leases of node '", node_.id, "'")));
  PgArgs silent;
  silent.Int(now_ms - forget_after_ms);
  ATLAS_STORAGE_RETURN_IF_ERROR(
      pg().Exec("DELETE FROM nodes WHERE heartbeat_ms < $1", silent, "forget silent nodes")
          .status());
  return static_cast<uint32_t>(renewed.Changes());
}

absl::StatusOr<std::vector<JobRecord>> PgAtlasDb::TakeJobs(std::string_view candidates,
                                                           int64_t extra, int limit,
                                                           std::string_view what) {
  const int64_t now_ms = NowUnixMs();
  PgArgs args;
  args.Text(node_.id)
      .Int(now_ms)
      .Int(now_ms + node_.lease_ms)
      .Int(static_cast<int>(JobState::kQueued))
      .Int(extra)
      .Int(limit);
  const std::string sql =
      Cat("UPDATE jobs SET owner_node = $1, lease_expiry_ms = $3::bigint, state = $4::integer, "
          "updated_ms = $2::bigint WHERE job_id IN (",
          candidates,
          ") RETURNING job_id, submap_id, version, state, stage, reason, created_ms, "
          "updated_ms, kind, owner_node, lease_expiry_ms");
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult taken, pg().Exec(sql.c_str(), args, Cat(what, " for node '", node_.id, "'")));
  std::vector<JobRecord> jobs;
  for (int row = 0; row < taken.rows(); ++row) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(JobRecord job, ReadJobRow(taken.Row(row)));
    jobs.push_back(std::move(job));
  }
  std::sort(jobs.begin(), jobs.end(),
            [](const JobRecord& a, const JobRecord& b) { return a.job_id < b.job_id; });
  return jobs;
}

absl::StatusOr<std::vector<JobRecord>> PgAtlasDb::TakeExpiredJobs(int limit) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("take over expired jobs"));
  return TakeJobs(
      "SELECT job_id FROM jobs WHERE state IN ($4::integer, $5::integer) "
      "AND lease_expiry_ms < $2::bigint ORDER BY job_id LIMIT $6 FOR UPDATE SKIP LOCKED",
      static_cast<int>(JobState::kRunning), limit, "take over expired jobs");
}

absl::StatusOr<std::vector<JobRecord>> PgAtlasDb::TakeWaitingJobs(int limit, int64_t waited_ms) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("take over waiting jobs"));
  // Only jobs a node holds: released and expired ones are TakeExpiredJobs' to take.
  return TakeJobs(
      "SELECT job_id FROM jobs WHERE state = $4::integer AND owner_node <> $1 "
      "AND owner_node <> '' AND lease_expiry_ms >= $2::bigint "
      "AND updated_ms <= $2::bigint - $5::bigint ORDER BY job_id LIMIT $6 FOR UPDATE SKIP LOCKED",
      waited_ms, limit, "take over waiting jobs");
}

absl::Status PgAtlasDb::LeaveCluster() {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("leave the cluster"));
  PgArgs args;
  args.Text(node_.id)
      .Int(NowUnixMs())
      .Int(static_cast<int>(JobState::kQueued))
      .Int(static_cast<int>(JobState::kRunning));
  ATLAS_STORAGE_RETURN_IF_ERROR(
      pg().Exec("UPDATE jobs SET owner_node = '', lease_expiry_ms = 0, state = $3::integer, "
                "updated_ms = $2 WHERE owner_node = $1 AND state IN ($3::integer, $4::integer)",
                args, Cat("release the jobs of node '", node_.id, "'"))
          .status());
  PgArgs node;
  node.Text(node_.id);
  return pg()
      .Exec("DELETE FROM nodes WHERE node_id = $1", node, Cat("remove node '", node_.id, "'"))
      .status();
}

absl::StatusOr<std::vector<AtlasDb::JobChange>> PgAtlasDb::WaitJobChanges(int timeout_ms) {
  ATLAS_STORAGE_RETURN_IF_ERROR(CheckNode("wait for job changes"));
  if (!listening_) {
    ATLAS_STORAGE_RETURN_IF_ERROR(pg().Listen(kJobChannel));
    listening_ = true;
  }
  absl::StatusOr<std::vector<PgConnection::Notification>> notes =
      pg().WaitNotifications(timeout_ms);
  if (!notes.ok()) {
    listening_ = false;  // a reconnect starts a session that listens to nothing
    return notes.status();
  }
  std::vector<JobChange> changes;
  for (const PgConnection::Notification& note : *notes) {
    if (note.channel != kJobChannel) continue;
    if (std::optional<JobChange> change = ParseJobChange(note.payload)) {
      changes.push_back(std::move(*change));
    }
  }
  return changes;
}

absl::StatusOr<AtlasDb::ChangeCounts> PgAtlasDb::ReadChangeCounts() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult counts,
      pg().Exec("SELECT graph, poses FROM atlas_changes", PgArgs(), "read the change counts"));
  if (counts.rows() != 1) {
    return absl::DataLossError(
        Cat("storage: read the change counts: atlas_changes holds ", counts.rows(), " rows"));
  }
  return ChangeCounts{counts.Row(0).ColumnInt64(0), counts.Row(0).ColumnInt64(1)};
}

}  // namespace atlas::storage::internal
