#include "atlas/server/coordinator.h"

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/common/printable.h"
#include "atlas/server/conversions.h"
#include "atlas/server/hint_edges.h"
#include "atlas/server/id_check.h"

namespace atlas::server {
namespace {

int64_t NowUnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Stores the hint edge the submap's own hint gives over the stored submaps (both versions latest).
absl::Status InsertHintEdgesOf(storage::AtlasDb& db, const std::string& submap_id) {
  auto submaps = db.ListLatestSubmaps();
  if (!submaps.ok()) return submaps.status();
  for (size_t i = 0; i < submaps->size(); ++i) {
    if ((*submaps)[i].submap_id != submap_id) continue;
    for (const storage::EdgeRecord& edge : OwnHintEdges(*submaps, i)) {
      if (auto inserted = db.InsertEdge(edge); !inserted.ok()) return inserted.status();
    }
  }
  return absl::OkStatus();
}

absl::Status QueueFullError(int capacity) {
  return absl::ResourceExhaustedError(
      absl::StrCat("job queue is full (", capacity, " jobs queued or running); retry later"));
}

// NOT_FOUND unless the relative hint's reference is stored. Asked with the insert, under the
// same database lock, so that a delete cannot commit between the check and the insert.
absl::Status CheckReferenceStored(storage::AtlasDb& db, const storage::SubmapRecord& submap) {
  if (submap.hint_kind != storage::PoseHintKind::kRelative) return absl::OkStatus();
  auto reference = db.GetSubmap(submap.hint_reference_id);
  if (absl::IsNotFound(reference.status())) {
    return absl::NotFoundError(absl::StrCat(
        "reference submap '", common::Printable(submap.hint_reference_id), "' not found"));
  }
  return reference.status();
}

// RESOURCE_EXHAUSTED when storing `upload_bytes` more would take the stored octree bytes (every
// version) over `max_total_bytes` (0 = no cap). Asked under the lock of the insert, so that two
// uploads cannot both fit into the same room.
absl::Status CheckStoredTotal(storage::AtlasDb& db, uint64_t upload_bytes,
                              uint64_t max_total_bytes) {
  if (max_total_bytes == 0) return absl::OkStatus();
  auto stored = db.StoredBlobBytes();
  if (!stored.ok()) return stored.status();
  if (upload_bytes <= max_total_bytes && *stored <= max_total_bytes - upload_bytes) {
    return absl::OkStatus();
  }
  return absl::ResourceExhaustedError(
      absl::StrCat("stored octrees total ", *stored, " bytes; an upload of ", upload_bytes,
                   " bytes would exceed max_total_bytes (", max_total_bytes,
                   "); delete submaps or raise the cap"));
}

}  // namespace

Coordinator::Coordinator(const Params& params, std::unique_ptr<storage::AtlasDb> db,
                         alignment::Aligner aligner, std::shared_ptr<spdlog::logger> logger)
    : params_(params),
      logger_(std::move(logger)),
      db_(std::move(db)),
      cache_(OctreeCache::Params{params.cache_bytes}),
      prepared_(PreparedCache::Params{params.prepared_cache_bytes}),
      aligner_(std::move(aligner)),
      runner_(JobServices{db_, cache_, prepared_, view_, events_, aligner_, cancel_, logger_,
                          params.jobs, params.node_id},
              stopping_),
      regions_(db_, cache_, view_,
               RegionService::Params{params.region_threads, true, params.region_limits}),
      optimizer_(params.pose_graph, db_, view_, pool_, logger_),
      pool_(WorkerPool::Params{params.workers, params.queue_capacity}) {
  view_.SetChangeListener([this] { optimizer_.Request(); });
  if (!params_.node_id.empty()) view_.TrackChanges();
}

Coordinator::~Coordinator() { Shutdown(std::chrono::milliseconds(0)); }

absl::Status Coordinator::Start() {
  RemoveStaleBackupCopies();
  auto pending =
      db_.With([this](storage::AtlasDb& db) -> absl::StatusOr<std::vector<storage::JobRecord>> {
        if (auto status = view_.Refresh(db); !status.ok()) return status;
        // Other nodes may be running the jobs of the atlas: only expired leases are taken.
        if (!params_.node_id.empty()) return std::vector<storage::JobRecord>();
        return db.RequeueUnfinishedJobs();
      });
  if (!pending.ok()) return pending.status();
  for (const storage::JobRecord& job : *pending) {
    events_.Publish(job);
    Enqueue(job.job_id, /*reserved=*/false);
  }
  if (!pending->empty()) {
    logger_->info("event=jobs_requeued count={}", pending->size());
  }
  return absl::OkStatus();
}

void Coordinator::Enqueue(uint64_t job_id, bool reserved) {
  auto task = [this, job_id] { runner_.Run(job_id); };
  // A job that throws (bad_alloc, a library's exception) ends failed; atlasd goes on.
  auto on_exception = [this, job_id](std::string_view what) {
    runner_.FailUnexpected(job_id, what);
  };
  if (reserved) {
    pool_.SubmitReserved(task, on_exception);
  } else {
    pool_.SubmitUnbounded(task, on_exception);
  }
}

void Coordinator::Shutdown(std::chrono::milliseconds grace) {
  if (shut_down_) return;
  shut_down_ = true;
  stopping_ = true;
  optimizer_.Stop();
  events_.Close();
  if (keeper_) keeper_->StopTakeovers();  // the leases are still renewed while jobs end
  if (!pool_.WaitIdle(grace)) {
    logger_->warn("event=shutdown_grace_expired in_flight={} action=cancel", pool_.in_flight());
    cancel_.Cancel();
  }
  pool_.Join();
  if (keeper_) {
    keeper_->Stop();
    // The jobs this node leaves unfinished go to the other nodes now, not after their leases.
    if (absl::Status left = keeper_->Leave(); !left.ok()) {
      logger_->warn("event=node_leave_failed error=\"{}\"", std::string(left.message()));
    }
  }
}

absl::Status Coordinator::CheckUploadSize(uint64_t bytes) const {
  if (bytes <= params_.max_upload_bytes) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(
      "upload of ", bytes, " bytes exceeds max_upload_bytes (", params_.max_upload_bytes, ")"));
}

absl::StatusOr<storage::AtlasDb::Inserted> Coordinator::Upload(storage::SubmapRecord submap,
                                                               std::string bytes,
                                                               const alignment::StopCheck& stop) {
  if (stopping_) return absl::UnavailableError("atlasd is shutting down");
  if (auto status = CheckId(submap.robot_id, "robot_id"); !status.ok()) return status;
  if (auto status = CheckId(submap.submap_id, "submap_id"); !status.ok()) return status;
  if (auto size = CheckUploadSize(bytes.size()); !size.ok()) return size;
  if (bytes.empty()) return absl::InvalidArgumentError("upload has no octree bytes");
  if (submap.hint_kind == storage::PoseHintKind::kRelative) {
    if (auto status = CheckId(submap.hint_reference_id, "pose.relative.reference_submap_id");
        !status.ok()) {
      return status;
    }
    if (submap.hint_reference_id == submap.submap_id) {
      return absl::InvalidArgumentError("a submap cannot be relative to itself");
    }
  }

  // Decode to validate: nothing is stored unless the bytes are a whole octree.
  auto tree = alignment::DecodeOctree(bytes, CodecFormat(submap.format));
  if (!tree.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("octree bytes rejected: ", tree.status().message()));
  }
  const alignment::OctreeSummary summary = alignment::Summarize(**tree);
  if (summary.known_bounds.Empty() || !summary.known_bounds.IsValid()) {
    return absl::InvalidArgumentError("octree has no known (occupied or free) voxels");
  }
  submap.resolution = summary.resolution;
  submap.node_count = summary.node_count;
  submap.byte_size = bytes.size();
  submap.bounding_box = AxisBoxFromBox(summary.known_bounds);
  submap.uploaded_unix_ms = NowUnixMs();

  if (!pool_.TryReserve()) {
    return QueueFullError(params_.queue_capacity);
  }
  auto inserted = db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::AtlasDb::Inserted> {
    if (auto stopped = stop ? stop() : absl::OkStatus(); !stopped.ok()) return stopped;
    if (auto stored = CheckReferenceStored(db, submap); !stored.ok()) return stored;
    if (auto room = CheckStoredTotal(db, bytes.size(), params_.max_total_bytes); !room.ok()) {
      return room;
    }
    auto stored = db.InsertSubmapVersion(submap, bytes, true);
    if (stored.ok()) RefreshView(db);
    return stored;
  });
  if (!inserted.ok()) {
    pool_.CancelReservation();
    return inserted.status();
  }
  // The decoded tree is the stored version's: keep it for the job and region queries.
  cache_.Erase(submap.submap_id);
  prepared_.Erase(submap.submap_id);
  OctreeCache::TreePtr shared(std::move(*tree));
  cache_.Put(submap.submap_id, inserted->submap.version, shared,
             OctreeCache::EstimateBytes(*shared));
  events_.Publish(inserted->job);
  logger_->info(
      "event=upload submap_id={} robot_id={} version={} bytes={} resolution={} nodes={} "
      "job_id={}",
      inserted->submap.submap_id, inserted->submap.robot_id, inserted->submap.version, bytes.size(),
      submap.resolution, submap.node_count, inserted->job.job_id);
  if (inserted->job.job_id != 0) {
    Enqueue(inserted->job.job_id, /*reserved=*/true);
  } else {
    pool_.CancelReservation();
  }
  return inserted;
}

absl::StatusOr<storage::JobRecord> Coordinator::QueueJob(const std::string& submap_id,
                                                         storage::JobKind kind) {
  if (stopping_) return absl::UnavailableError("atlasd is shutting down");
  if (auto status = CheckId(submap_id, "submap_id"); !status.ok()) return status;
  if (!pool_.TryReserve()) {
    return QueueFullError(params_.queue_capacity);
  }
  auto job = db_.With([&](storage::AtlasDb& db) { return db.InsertJob(submap_id, kind); });
  if (!job.ok()) {
    pool_.CancelReservation();
    return job.status();
  }
  events_.Publish(*job);
  logger_->info("event=job_queued job_id={} submap_id={} kind={}", job->job_id, submap_id,
                static_cast<int>(kind));
  Enqueue(job->job_id, /*reserved=*/true);
  return job;
}

void Coordinator::RefreshView(storage::AtlasDb& db) {
  // The write stands either way; the view is stale until a refresh succeeds.
  if (auto status = view_.Refresh(db); !status.ok()) {
    logger_->error("event=graph_refresh_failed error=\"{}\"", std::string(status.message()));
  }
}

absl::StatusOr<storage::AtlasDb::Deleted> Coordinator::Delete(const std::string& submap_id,
                                                              std::string_view only_robot_id) {
  if (auto status = CheckId(submap_id, "submap_id"); !status.ok()) return status;
  auto deleted = db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::AtlasDb::Deleted> {
    auto submaps = db.ListLatestSubmaps();
    if (!submaps.ok()) return submaps.status();
    // The odometry successor of the deleted submap now follows its predecessor.
    std::string successor;
    for (size_t i = 0; i < submaps->size(); ++i) {
      if ((*submaps)[i].submap_id != submap_id) continue;
      if (!only_robot_id.empty() && (*submaps)[i].robot_id != only_robot_id) {
        return absl::PermissionDeniedError(absl::StrCat(
            "submap '", submap_id, "' belongs to robot '",
            common::Printable((*submaps)[i].robot_id), "'; this caller may delete only robot '",
            std::string(only_robot_id), "''s"));
      }
      const int next = OdometrySuccessor(*submaps, i);
      if (next >= 0) successor = (*submaps)[next].submap_id;
    }
    auto result = db.DeleteSubmap(submap_id, [&](storage::AtlasDb& atlas) -> absl::Status {
      return successor.empty() ? absl::OkStatus() : InsertHintEdgesOf(atlas, successor);
    });
    if (result.ok()) RefreshView(db);
    return result;
  });
  if (!deleted.ok()) return deleted.status();
  cache_.Erase(submap_id);
  prepared_.Erase(submap_id);
  logger_->info("event=delete submap_id={} versions={} edges={}", submap_id, deleted->versions,
                deleted->edges);
  return deleted;
}

absl::StatusOr<std::pair<storage::SubmapRecord, std::string>> Coordinator::GetSubmap(
    const std::string& submap_id, uint32_t version) {
  if (auto status = CheckId(submap_id, "submap_id"); !status.ok()) return status;
  return db_.With(
      [&](storage::AtlasDb& db) -> absl::StatusOr<std::pair<storage::SubmapRecord, std::string>> {
        auto record = db.GetSubmap(submap_id, version);
        if (!record.ok()) return record.status();
        auto blob = db.GetSubmapBlob(submap_id, record->version);
        if (!blob.ok()) return blob.status();
        return std::make_pair(std::move(*record), std::move(*blob));
      });
}

absl::StatusOr<std::shared_ptr<const GraphModel>> Coordinator::Graph() {
  return view_.Current(db_);
}

alignment::StopCheck Coordinator::RegionStop(const alignment::StopCheck& stop) const {
  return [this, &stop]() -> absl::Status {
    if (stopping_) return absl::UnavailableError("atlasd is shutting down");
    return stop ? stop() : absl::OkStatus();
  };
}

absl::StatusOr<RegionResult> Coordinator::QueryRegion(const RegionQuery& query,
                                                      const alignment::StopCheck& stop) {
  if (auto status = CheckOptionalId(query.reference_submap_id, "reference_submap_id");
      !status.ok()) {
    return status;
  }
  return regions_.Query(query, RegionStop(stop));
}

absl::StatusOr<GridResult> Coordinator::QueryGrid(const GridQuery& query,
                                                  const alignment::StopCheck& stop) {
  if (auto status = CheckOptionalId(query.reference_submap_id, "reference_submap_id");
      !status.ok()) {
    return status;
  }
  return regions_.QueryGrid(query, RegionStop(stop));
}

absl::StatusOr<storage::JobRecord> Coordinator::GetJob(uint64_t job_id) {
  return db_.With([&](storage::AtlasDb& db) { return db.GetJob(job_id); });
}

absl::StatusOr<std::vector<storage::JobRecord>> Coordinator::ListJobs(bool active_only) {
  return db_.With([&](storage::AtlasDb& db) { return db.ListJobs(active_only); });
}

absl::StatusOr<Coordinator::StatusSnapshot> Coordinator::Status() {
  auto graph = Graph();
  if (!graph.ok()) return graph.status();
  StatusSnapshot snapshot;
  auto counts = db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::AtlasDb::Counts> {
    if (!params_.node_id.empty()) {
      auto nodes = db.ListNodes();
      if (!nodes.ok()) return nodes.status();
      snapshot.nodes = std::move(*nodes);
      auto jobs = db.ListJobs(/*active_only=*/true);
      if (!jobs.ok()) return jobs.status();
      snapshot.active_jobs = std::move(*jobs);
    }
    return db.CountAll();
  });
  if (!counts.ok()) return counts.status();
  snapshot.node_id = params_.node_id;
  snapshot.job_lease_ms = params_.node_id.empty() ? 0 : params_.job_lease_ms;
  snapshot.counts = *counts;
  snapshot.queued_jobs = static_cast<uint32_t>(counts->jobs_queued);
  snapshot.running_jobs = static_cast<uint32_t>(counts->jobs_running);
  snapshot.components = (*graph)->components.size();
  return snapshot;
}

}  // namespace atlas::server
