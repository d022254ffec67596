// Decoders of the submap, edge and job rows both backends read, so a damaged row is refused
// with the same DATA_LOSS message whichever database it came from. `Row` is a row of either
// backend (Statement for SQLite, PgRow for PostgreSQL): ColumnInt64, ColumnDouble, ColumnText,
// ColumnBlob by position and what() naming the query. Also the counts and a queued job's record.
//
// Thread safety: stateless functions; safe from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/storage/records.h"
#include "codec.h"
#include "str_cat.h"

namespace atlas::storage::internal {

// The columns, in this order: submap_id, version, robot_id, format, resolution, node_count,
// byte_size, bbox_min_x, bbox_min_y, bbox_min_z, bbox_max_x, bbox_max_y, bbox_max_z,
// uploaded_ms, hint_kind, hint_reference_id, hint_transform.
template <typename Row>
absl::StatusOr<SubmapRecord> ReadSubmapRow(const Row& row) {
  SubmapRecord submap;
  submap.submap_id = row.ColumnText(0);
  submap.version = static_cast<uint32_t>(row.ColumnInt64(1));
  submap.robot_id = row.ColumnText(2);
  const int64_t format = row.ColumnInt64(3);
  submap.resolution = row.ColumnDouble(4);
  submap.node_count = static_cast<uint64_t>(row.ColumnInt64(5));
  submap.byte_size = static_cast<uint64_t>(row.ColumnInt64(6));
  submap.bounding_box.min = {row.ColumnDouble(7), row.ColumnDouble(8), row.ColumnDouble(9)};
  submap.bounding_box.max = {row.ColumnDouble(10), row.ColumnDouble(11), row.ColumnDouble(12)};
  submap.uploaded_unix_ms = row.ColumnInt64(13);
  const int64_t hint_kind = row.ColumnInt64(14);
  submap.hint_reference_id = row.ColumnText(15);
  const std::optional<Eigen::Matrix4d> hint_transform = DecodeMatrix4d(row.ColumnBlob(16));

  const std::string name = Cat("submap '", submap.submap_id, "' v", submap.version);
  if (format != static_cast<int>(OctreeFileFormat::kBt) &&
      format != static_cast<int>(OctreeFileFormat::kOt)) {
    return absl::DataLossError(
        Cat("storage: ", row.what(), ": ", name, " has unknown format ", format));
  }
  if (hint_kind < static_cast<int>(PoseHintKind::kUnknown) ||
      hint_kind > static_cast<int>(PoseHintKind::kOdometry)) {
    return absl::DataLossError(
        Cat("storage: ", row.what(), ": ", name, " has unknown hint kind ", hint_kind));
  }
  if (!hint_transform) {
    return absl::DataLossError(
        Cat("storage: ", row.what(), ": ", name, " has a malformed hint transform"));
  }
  submap.format = static_cast<OctreeFileFormat>(format);
  submap.hint_kind = static_cast<PoseHintKind>(hint_kind);
  submap.hint_transform = *hint_transform;
  return submap;
}

// The columns, in this order: edge_id, from_submap_id, from_version, to_submap_id, to_version,
// transform, information, method, status, pinned, superseded_by, created_ms (scores are read
// by the caller).
template <typename Row>
absl::StatusOr<EdgeRecord> ReadEdgeColumns(const Row& row) {
  EdgeRecord edge;
  edge.edge_id = row.ColumnInt64(0);
  edge.from_submap_id = row.ColumnText(1);
  edge.from_version = static_cast<uint32_t>(row.ColumnInt64(2));
  edge.to_submap_id = row.ColumnText(3);
  edge.to_version = static_cast<uint32_t>(row.ColumnInt64(4));
  const std::optional<Eigen::Matrix4d> transform = DecodeMatrix4d(row.ColumnBlob(5));
  const std::optional<Information6d> information = DecodeInformation6d(row.ColumnBlob(6));
  edge.method = row.ColumnText(7);
  const int64_t status = row.ColumnInt64(8);
  edge.pinned = row.ColumnInt64(9) != 0;
  edge.superseded_by = row.ColumnInt64(10);
  edge.created_unix_ms = row.ColumnInt64(11);
  const auto damaged = [&](std::string_view why) {
    return absl::DataLossError(Cat("storage: ", row.what(), ": edge ", edge.edge_id, " ", why));
  };
  if (!transform) return damaged("has a malformed transform");
  if (!information) return damaged("has a malformed information matrix");
  if (status < static_cast<int>(EdgeStatus::kAccepted) ||
      status > static_cast<int>(EdgeStatus::kUnverified)) {
    return damaged(Cat("has unknown status ", status));
  }
  edge.T_from_to = *transform;
  edge.information = *information;
  edge.status = static_cast<EdgeStatus>(status);
  return edge;
}

// The columns, in this order: job_id, submap_id, version, state, stage, reason, created_ms,
// updated_ms, kind.
template <typename Row>
absl::StatusOr<JobRecord> ReadJobRow(const Row& row) {
  JobRecord job;
  job.job_id = static_cast<uint64_t>(row.ColumnInt64(0));
  job.submap_id = row.ColumnText(1);
  job.version = static_cast<uint32_t>(row.ColumnInt64(2));
  const int64_t state = row.ColumnInt64(3);
  job.stage = row.ColumnText(4);
  job.reason = row.ColumnText(5);
  job.created_unix_ms = row.ColumnInt64(6);
  job.updated_unix_ms = row.ColumnInt64(7);
  const int64_t kind = row.ColumnInt64(8);
  if (kind < static_cast<int>(JobKind::kUpload) || kind > static_cast<int>(JobKind::kRealign)) {
    return absl::DataLossError(
        Cat("storage: ", row.what(), ": job ", job.job_id, " has unknown kind ", kind));
  }
  job.kind = static_cast<JobKind>(kind);
  if (state < static_cast<int>(JobState::kQueued) || state > static_cast<int>(JobState::kFailed)) {
    return absl::DataLossError(
        Cat("storage: ", row.what(), ": job ", job.job_id, " has unknown state ", state));
  }
  job.state = static_cast<JobState>(state);
  job.owner_node = row.ColumnText(9);
  job.lease_expiry_unix_ms = row.ColumnInt64(10);
  return job;
}

// A node row: node_id, host, pid, address, started_ms, heartbeat_ms.
template <typename Row>
NodeRecord ReadNodeRow(const Row& row) {
  NodeRecord node;
  node.node_id = row.ColumnText(0);
  node.host = row.ColumnText(1);
  node.pid = row.ColumnInt64(2);
  node.address = row.ColumnText(3);
  node.started_unix_ms = row.ColumnInt64(4);
  node.heartbeat_unix_ms = row.ColumnInt64(5);
  return node;
}

// The columns, in this order: robots, distinct submap ids, versions, edges, queued jobs,
// running jobs.
template <typename Row>
AtlasDb::Counts ReadCounts(const Row& row) {
  AtlasDb::Counts counts;
  counts.robots = static_cast<uint64_t>(row.ColumnInt64(0));
  counts.submaps = static_cast<uint64_t>(row.ColumnInt64(1));
  counts.versions = static_cast<uint64_t>(row.ColumnInt64(2));
  counts.edges = static_cast<uint64_t>(row.ColumnInt64(3));
  counts.jobs_queued = static_cast<uint64_t>(row.ColumnInt64(4));
  counts.jobs_running = static_cast<uint64_t>(row.ColumnInt64(5));
  counts.jobs_active = counts.jobs_queued + counts.jobs_running;
  return counts;
}

// The record of a job just queued with id `job_id`.
inline JobRecord QueuedJob(uint64_t job_id, std::string_view submap_id, uint32_t version,
                           JobKind kind, int64_t now_ms) {
  JobRecord job;
  job.job_id = job_id;
  job.kind = kind;
  job.submap_id = std::string(submap_id);
  job.version = version;
  job.state = JobState::kQueued;
  job.created_unix_ms = now_ms;
  job.updated_unix_ms = now_ms;
  return job;
}

}  // namespace atlas::storage::internal
