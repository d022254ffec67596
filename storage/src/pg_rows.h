// Row operations on a PostgreSQL atlas shared by several PgAtlasDb calls. No transaction of
// their own: the caller's write or read unit holds them together.
//
// Thread safety: stateless functions; the connection itself is single-threaded.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"
#include "pg_connection.h"

namespace atlas::storage::internal {

// The latest version (version 0) or the given one; NOT_FOUND naming the id (and version).
absl::StatusOr<SubmapRecord> SelectPgSubmap(PgConnection& pg, std::string_view submap_id,
                                            uint32_t version);
// The latest stored version of the id, 0 when none is stored.
absl::StatusOr<uint32_t> SelectPgLatestVersion(PgConnection& pg, std::string_view submap_id);
// Deletes the edges with the submap at either end whose method starts with `method_prefix`
// ("" = all); returns how many.
absl::StatusOr<uint32_t> DeletePgEdgesTouching(PgConnection& pg, std::string_view submap_id,
                                               std::string_view method_prefix);
// The node a connection works for (AtlasDb::Params::node_id; an empty id = none) and how long
// the leases it takes last.
struct PgNode {
  std::string id;
  int64_t lease_ms = 0;
};

// Queues a job for a stored version, leased to `node` when it has an id; returns it with its id.
absl::StatusOr<JobRecord> InsertPgJob(PgConnection& pg, const PgNode& node,
                                      std::string_view submap_id, uint32_t version, JobKind kind,
                                      int64_t now_ms);
// Jobs by id; all, or only the queued and running ones.
absl::StatusOr<std::vector<JobRecord>> SelectPgJobs(PgConnection& pg, bool active_only);

}  // namespace atlas::storage::internal
