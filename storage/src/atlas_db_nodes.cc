// SqliteAtlasDb: nodes and job leases. One atlasd serves an SQLite file (its lock file refuses
// a second), so the file keeps an empty nodes table and leases no job; these calls say so.
#include <string_view>

#include "record_rows.h"
#include "sqlite_atlas_db.h"
#include "statement.h"
#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage {
namespace {

absl::Status SingleNodeError(std::string_view what) {
  return absl::FailedPreconditionError(
      internal::Cat("storage: ", what,
                    ": an SQLite atlas is served by one atlasd; several nodes need a "
                    "PostgreSQL atlas"));
}

}  // namespace

absl::Status internal::SqliteAtlasDb::RegisterNode(const NodeRecord& /*node*/) {
  return SingleNodeError("register node");
}

absl::StatusOr<std::vector<NodeRecord>> internal::SqliteAtlasDb::ListNodes() {
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      internal::Statement query,
      internal::Statement::Prepare(handle(),
                                   "SELECT node_id, host, pid, address, started_ms, heartbeat_ms "
                                   "FROM nodes ORDER BY started_ms, node_id",
                                   "list nodes"));
  std::vector<NodeRecord> nodes;
  while (true) {
    ATLAS_STORAGE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    nodes.push_back(internal::ReadNodeRow(query));
  }
  return nodes;
}

absl::StatusOr<uint32_t> internal::SqliteAtlasDb::RenewLeases(int64_t /*forget_after_ms*/) {
  return SingleNodeError("renew leases");
}

absl::StatusOr<std::vector<JobRecord>> internal::SqliteAtlasDb::TakeExpiredJobs(int /*limit*/) {
  return SingleNodeError("take over expired jobs");
}

absl::StatusOr<std::vector<JobRecord>> internal::SqliteAtlasDb::TakeWaitingJobs(
    int /*limit*/, int64_t /*waited_ms*/) {
  return SingleNodeError("take over waiting jobs");
}

absl::Status internal::SqliteAtlasDb::LeaveCluster() {
  return SingleNodeError("leave the cluster");
}

absl::StatusOr<std::vector<AtlasDb::JobChange>> internal::SqliteAtlasDb::WaitJobChanges(
    int /*timeout_ms*/) {
  return SingleNodeError("wait for job changes");
}

absl::StatusOr<AtlasDb::ChangeCounts> internal::SqliteAtlasDb::ReadChangeCounts() {
  return SingleNodeError("read the change counts");
}

}  // namespace atlas::storage
