#include "pg_leases.h"

#include "status_macros.h"
#include "str_cat.h"

namespace atlas::storage::internal {
namespace {

// Why a node's update of `job_id` changed nothing: the job is gone, or another holds it.
absl::Status RefusedUpdate(PgConnection& pg, const PgNode& node, uint64_t job_id) {
  PgArgs args;
  args.Int(static_cast<int64_t>(job_id));
  ATLAS_STORAGE_ASSIGN_OR_RETURN(PgResult holder,
                                 pg.Exec("SELECT owner_node FROM jobs WHERE job_id = $1", args,
                                         Cat("find the holder of job ", job_id)));
  if (holder.rows() == 0) {
    return absl::NotFoundError(Cat("storage: update job ", job_id, ": job not found"));
  }
  const std::string owner = holder.Row(0).ColumnText(0);
  return absl::FailedPreconditionError(
      Cat("storage: update job ", job_id, ": lease lost: node '", node.id, "' does not hold it (",
          owner.empty() ? std::string("no node") : Cat("node '", owner, "'"), " does)"));
}

}  // namespace

absl::Status UpdatePgJob(PgConnection& pg, const PgNode& node, uint64_t job_id, JobState state,
                         std::string_view stage, std::string_view reason, int64_t now_ms) {
  PgArgs args;
  args.Int(static_cast<int64_t>(job_id))
      .Int(static_cast<int>(state))
      .Text(stage)
      .Text(reason)
      .Int(now_ms)
      .Text(node.id)
      .Int(node.lease_ms);
  ATLAS_STORAGE_ASSIGN_OR_RETURN(
      PgResult updated,
      pg.Exec("UPDATE jobs SET state = $2, stage = $3, reason = $4, updated_ms = $5, "
              "lease_expiry_ms = CASE WHEN $6::text = '' THEN lease_expiry_ms "
              "ELSE $5 + $7::bigint END "
              "WHERE job_id = $1 AND ($6::text = '' OR owner_node = $6::text)",
              args, Cat("update job ", job_id)));
  if (updated.Changes() == 0) return RefusedUpdate(pg, node, job_id);
  return absl::OkStatus();
}

}  // namespace atlas::storage::internal
