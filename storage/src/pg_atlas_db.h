// The PostgreSQL backend of AtlasDb: one libpq connection to a database that several atlasd
// nodes may share. Writes run one at a time across all connections (pg_transaction.h).
// Its calls are spread over pg_submaps.cc (opening, submaps, deletes, pins, counts), pg_edges.cc,
// pg_jobs_poses.cc and pg_nodes.cc (nodes, job leases, change notices).
//
// Thread safety: NOT thread-safe, like AtlasDb.
#pragma once

#include <memory>
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "pg_connection.h"
#include "pg_rows.h"

namespace atlas::storage::internal {

class PgAtlasDb final : public AtlasDb {
 public:
  // Connects to params.path (a PostgreSQL URL) and migrates the schema.
  static absl::StatusOr<std::unique_ptr<AtlasDb>> Open(const Params& params);

  int SchemaVersion() const override;
  absl::StatusOr<Inserted> InsertSubmapVersion(const SubmapRecord& submap, std::string_view blob,
                                               bool queue_job) override;
  absl::StatusOr<SubmapRecord> GetSubmap(std::string_view submap_id, uint32_t version) override;
  absl::StatusOr<std::string> GetSubmapBlob(std::string_view submap_id, uint32_t version) override;
  absl::StatusOr<uint64_t> StoredBlobBytes() override;
  absl::StatusOr<std::vector<SubmapRecord>> ListLatestSubmaps(std::string_view robot_id) override;
  absl::StatusOr<Deleted> DeleteSubmap(
      std::string_view submap_id, const std::function<absl::Status(AtlasDb&)>& relink) override;
  absl::StatusOr<EdgeRecord> InsertEdge(const EdgeRecord& edge) override;
  absl::StatusOr<EdgeRecord> GetEdge(int64_t edge_id) override;
  absl::StatusOr<std::vector<EdgeRecord>> ListEdges() override;
  absl::StatusOr<std::vector<EdgeRecord>> ListEdgesOf(std::string_view submap_id) override;
  absl::Status SetEdgeStatus(int64_t edge_id, EdgeStatus status, int64_t superseded_by) override;
  absl::Status SetEdgePinned(int64_t edge_id, bool pinned) override;
  absl::StatusOr<std::vector<EdgeRecord>> ReplaceEdgesOf(
      std::string_view submap_id, const std::vector<std::string>& method_prefixes,
      const std::vector<EdgeRecord>& edges) override;
  absl::StatusOr<std::vector<EdgeRecord>> CommitEdges(const EdgeCommit& commit) override;
  absl::Status PinAnchor(std::string_view submap_id) override;
  absl::StatusOr<std::vector<AnchorPin>> ListAnchorPins() override;
  absl::StatusOr<int64_t> StorePoseSet(const PoseSet& set) override;
  absl::StatusOr<PoseSet> NewestPoseSet() override;
  absl::StatusOr<JobRecord> InsertJob(std::string_view submap_id, JobKind kind) override;
  absl::StatusOr<JobRecord> GetJob(uint64_t job_id) override;
  absl::StatusOr<std::vector<JobRecord>> ListJobs(bool active_only) override;
  absl::StatusOr<std::vector<JobRecord>> RequeueUnfinishedJobs() override;
  absl::Status UpdateJob(uint64_t job_id, JobState state, std::string_view stage,
                         std::string_view reason) override;
  using AtlasDb::Backup;
  absl::StatusOr<BackupReport> Backup(const std::string& dest_path, const BackupParams& params,
                                      const BackupStop& stop) override;
  absl::Status RegisterNode(const NodeRecord& node) override;
  absl::StatusOr<std::vector<NodeRecord>> ListNodes() override;
  absl::StatusOr<uint32_t> RenewLeases(int64_t forget_after_ms) override;
  absl::StatusOr<std::vector<JobRecord>> TakeExpiredJobs(int limit) override;
  absl::StatusOr<std::vector<JobRecord>> TakeWaitingJobs(int limit, int64_t waited_ms) override;
  absl::Status LeaveCluster() override;
  absl::StatusOr<std::vector<JobChange>> WaitJobChanges(int timeout_ms) override;
  absl::StatusOr<ChangeCounts> ReadChangeCounts() override;
  absl::StatusOr<Counts> CountAll() override;

 private:
  PgAtlasDb(std::unique_ptr<PgConnection> connection, PgNode node)
      : connection_(std::move(connection)), node_(std::move(node)) {}
  PgConnection& pg() const { return *connection_; }
  // FAILED_PRECONDITION unless this connection works for a node.
  absl::Status CheckNode(std::string_view what) const;
  // Sets queued and leases to this node the jobs `candidates` selects (a SELECT of job ids whose
  // rows it locks FOR UPDATE SKIP LOCKED), by job id. Bound: $1 this node, $2 now (Unix ms),
  // $3 the lease expiry, $4 the queued state, $5 `extra`, $6 `limit`.
  absl::StatusOr<std::vector<JobRecord>> TakeJobs(std::string_view candidates, int64_t extra,
                                                  int limit, std::string_view what);

  std::unique_ptr<PgConnection> connection_;
  const PgNode node_;
  bool listening_ = false;
};

}  // namespace atlas::storage::internal
