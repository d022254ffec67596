// The SQLite backend of AtlasDb: one SQLite connection to a file (or ":memory:") in WAL mode.
// Its calls are spread over atlas_db.cc (submaps, deletes, pins, backup, counts),
// atlas_db_edges.cc, atlas_db_jobs.cc, atlas_db_poses.cc and atlas_db_nodes.cc.
//
// Thread safety: NOT thread-safe, like AtlasDb.
#pragma once

#include <memory>
#include <utility>

#include "atlas/storage/atlas_db.h"
#include "connection.h"

namespace atlas::storage::internal {

class SqliteAtlasDb final : public AtlasDb {
 public:
  // Opens the file, applies the connection pragmas and migrates the schema.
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
  explicit SqliteAtlasDb(std::unique_ptr<Connection> connection)
      : connection_(std::move(connection)) {}
  sqlite3* handle() const { return connection_->handle(); }

  std::unique_ptr<Connection> connection_;
};

}  // namespace atlas::storage::internal
