// Job updates on a PostgreSQL atlas shared by several atlasd nodes: a node's connection changes
// a job only while the node holds its lease, and each change extends the lease. No transaction
// of their own: the caller's unit holds them (CommitEdges sets its job done in its own).
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "atlas/storage/records.h"
#include "pg_connection.h"
#include "pg_rows.h"

namespace atlas::storage::internal {

// Sets the job's state, stage and reason (updated at now_ms). With a node id: only while the
// job is leased to that node, extended to now_ms + lease_ms; FAILED_PRECONDITION naming the
// holder otherwise ("lease lost"). NOT_FOUND naming the id.
absl::Status UpdatePgJob(PgConnection& pg, const PgNode& node, uint64_t job_id, JobState state,
                         std::string_view stage, std::string_view reason, int64_t now_ms);

}  // namespace atlas::storage::internal
