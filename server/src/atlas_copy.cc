#include "atlas/server/atlas_copy.h"

#include <set>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "atlas/server/access_policy.h"

namespace atlas::server {
namespace {

#define ATLAS_COPY_RETURN_IF_ERROR(expr)           \
  do {                                             \
    const absl::Status atlas_status_ = (expr);     \
    if (!atlas_status_.ok()) return atlas_status_; \
  } while (false)

absl::Status Context(const absl::Status& status, const std::string& what) {
  return absl::Status(status.code(), absl::StrCat("copy atlas: ", what, ": ", status.message()));
}

absl::Status CopySubmapVersions(storage::AtlasDb& source, storage::AtlasDb& dest,
                                const storage::SubmapRecord& latest, AtlasCopyReport& report) {
  for (uint32_t version = 1; version <= latest.version; ++version) {
    const std::string name = absl::StrCat("submap '", latest.submap_id, "' v", version);
    auto record = source.GetSubmap(latest.submap_id, version);
    if (absl::IsNotFound(record.status())) {
      return absl::FailedPreconditionError(
          absl::StrCat("copy atlas: ", name,
                       " is not stored (the id was deleted and uploaded again); the "
                       "copy would renumber its versions, so nothing was copied past it"));
    }
    if (!record.ok()) return Context(record.status(), name);
    auto blob = source.GetSubmapBlob(latest.submap_id, version);
    if (!blob.ok()) return Context(blob.status(), name);
    auto inserted = dest.InsertSubmapVersion(*record, *blob, /*queue_job=*/false);
    if (!inserted.ok()) return Context(inserted.status(), name);
    if (inserted->submap.version != version) {
      return absl::InternalError(
          absl::StrCat("copy atlas: ", name, " was stored as version ", inserted->submap.version));
    }
    ++report.versions;
    report.blob_bytes += blob->size();
  }
  return absl::OkStatus();
}

absl::Status CopySubmaps(storage::AtlasDb& source, storage::AtlasDb& dest,
                         AtlasCopyReport& report) {
  auto latest = source.ListLatestSubmaps();
  if (!latest.ok()) return Context(latest.status(), "list submaps");
  std::set<std::string> robots;
  for (const storage::SubmapRecord& submap : *latest) {
    ATLAS_COPY_RETURN_IF_ERROR(CopySubmapVersions(source, dest, submap, report));
    robots.insert(submap.robot_id);
  }
  report.submaps = latest->size();
  report.robots = robots.size();
  return absl::OkStatus();
}

// Superseded edges are stored accepted first and marked once their replacement (a later edge)
// has its id in the copy.
absl::Status CopyEdges(storage::AtlasDb& source, storage::AtlasDb& dest, AtlasCopyReport& report) {
  auto edges = source.ListEdges();
  if (!edges.ok()) return Context(edges.status(), "list edges");
  for (const storage::EdgeRecord& edge : *edges) {
    storage::EdgeRecord copy = edge;
    copy.edge_id = 0;
    if (edge.status == storage::EdgeStatus::kSuperseded) {
      copy.status = storage::EdgeStatus::kAccepted;
      copy.superseded_by = 0;
    }
    auto stored = dest.InsertEdge(copy);
    if (!stored.ok()) return Context(stored.status(), absl::StrCat("edge ", edge.edge_id));
    report.edge_ids[edge.edge_id] = stored->edge_id;
  }
  for (const storage::EdgeRecord& edge : *edges) {
    if (edge.status != storage::EdgeStatus::kSuperseded) continue;
    const auto replacement = report.edge_ids.find(edge.superseded_by);
    if (replacement == report.edge_ids.end()) {
      return absl::FailedPreconditionError(
          absl::StrCat("copy atlas: edge ", edge.edge_id, " is superseded by edge ",
                       edge.superseded_by, ", which is no longer stored"));
    }
    ATLAS_COPY_RETURN_IF_ERROR(dest.SetEdgeStatus(
        report.edge_ids.at(edge.edge_id), storage::EdgeStatus::kSuperseded, replacement->second));
  }
  report.edges = edges->size();
  return absl::OkStatus();
}

absl::Status CopyPinsPosesJobs(storage::AtlasDb& source, storage::AtlasDb& dest,
                               AtlasCopyReport& report) {
  auto pins = source.ListAnchorPins();
  if (!pins.ok()) return Context(pins.status(), "list anchor pins");
  for (const storage::AtlasDb::AnchorPin& pin : *pins) {
    ATLAS_COPY_RETURN_IF_ERROR(dest.PinAnchor(pin.submap_id));
  }
  report.anchor_pins = pins->size();
  auto poses = source.NewestPoseSet();
  if (!poses.ok()) return Context(poses.status(), "read the pose set");
  if (poses->pose_version != 0) {
    storage::PoseSet copy = *poses;
    copy.suspects.clear();
    for (storage::SuspectEdge suspect : poses->suspects) {
      const auto mapped = report.edge_ids.find(suspect.edge_id);
      if (mapped == report.edge_ids.end()) continue;  // names an edge no longer stored
      suspect.edge_id = mapped->second;
      copy.suspects.push_back(suspect);
    }
    ATLAS_COPY_RETURN_IF_ERROR(dest.StorePoseSet(copy).status());
    report.poses = copy.poses.size();
  }
  auto jobs = source.ListJobs(/*active_only=*/false);
  if (!jobs.ok()) return Context(jobs.status(), "list jobs");
  for (const storage::JobRecord& job : *jobs) {
    if (job.state != storage::JobState::kQueued && job.state != storage::JobState::kRunning) {
      ++report.jobs_left_behind;
      continue;
    }
    ATLAS_COPY_RETURN_IF_ERROR(dest.InsertJob(job.submap_id, job.kind).status());
    ++report.jobs_requeued;
  }
  return absl::OkStatus();
}

bool SameSubmap(const storage::SubmapRecord& a, const storage::SubmapRecord& b) {
  return a.submap_id == b.submap_id && a.robot_id == b.robot_id && a.version == b.version &&
         a.format == b.format && a.resolution == b.resolution && a.node_count == b.node_count &&
         a.byte_size == b.byte_size && a.bounding_box.min == b.bounding_box.min &&
         a.bounding_box.max == b.bounding_box.max && a.uploaded_unix_ms == b.uploaded_unix_ms &&
         a.hint_kind == b.hint_kind && a.hint_reference_id == b.hint_reference_id &&
         a.hint_transform == b.hint_transform;
}

bool SameEdge(const storage::EdgeRecord& a, const storage::EdgeRecord& b,
              const std::map<int64_t, int64_t>& edge_ids) {
  const auto superseded_by = edge_ids.find(a.superseded_by);
  const int64_t expected_superseded_by =
      a.superseded_by == 0 || superseded_by == edge_ids.end() ? 0 : superseded_by->second;
  return a.from_submap_id == b.from_submap_id && a.from_version == b.from_version &&
         a.to_submap_id == b.to_submap_id && a.to_version == b.to_version &&
         a.T_from_to == b.T_from_to && a.information == b.information && a.method == b.method &&
         a.scores == b.scores && a.status == b.status && a.pinned == b.pinned &&
         b.superseded_by == expected_superseded_by && a.created_unix_ms == b.created_unix_ms;
}

absl::Status Differs(const std::string& what) {
  return absl::DataLossError(absl::StrCat("verify copy: ", what));
}

absl::Status VerifySubmaps(storage::AtlasDb& source, storage::AtlasDb& dest) {
  auto latest = source.ListLatestSubmaps();
  if (!latest.ok()) return latest.status();
  for (const storage::SubmapRecord& submap : *latest) {
    for (uint32_t version = 1; version <= submap.version; ++version) {
      const std::string name = absl::StrCat("submap '", submap.submap_id, "' v", version);
      auto a = source.GetSubmap(submap.submap_id, version);
      auto b = dest.GetSubmap(submap.submap_id, version);
      if (!a.ok() || !b.ok()) return Differs(absl::StrCat(name, " cannot be read on both"));
      if (!SameSubmap(*a, *b)) return Differs(absl::StrCat(name, ": the records differ"));
      auto blob_a = source.GetSubmapBlob(submap.submap_id, version);
      auto blob_b = dest.GetSubmapBlob(submap.submap_id, version);
      if (!blob_a.ok() || !blob_b.ok()) return Differs(absl::StrCat(name, ": blob unreadable"));
      if (Sha256Hex(*blob_a) != Sha256Hex(*blob_b)) {
        return Differs(absl::StrCat(name, ": the blob's SHA-256 differs"));
      }
    }
  }
  return absl::OkStatus();
}

absl::Status VerifyEdgesPinsPoses(storage::AtlasDb& source, storage::AtlasDb& dest,
                                  const std::map<int64_t, int64_t>& edge_ids) {
  auto edges = source.ListEdges();
  if (!edges.ok()) return edges.status();
  for (const storage::EdgeRecord& edge : *edges) {
    const auto mapped = edge_ids.find(edge.edge_id);
    if (mapped == edge_ids.end()) return Differs(absl::StrCat("edge ", edge.edge_id, " missing"));
    auto copy = dest.GetEdge(mapped->second);
    if (!copy.ok() || !SameEdge(edge, *copy, edge_ids)) {
      return Differs(absl::StrCat("edge ", edge.edge_id, " (copy's ", mapped->second, ")"));
    }
  }
  auto pins_a = source.ListAnchorPins();
  auto pins_b = dest.ListAnchorPins();
  if (!pins_a.ok() || !pins_b.ok() || pins_a->size() != pins_b->size()) {
    return Differs("the anchor pins");
  }
  for (size_t i = 0; i < pins_a->size(); ++i) {
    if ((*pins_a)[i].submap_id != (*pins_b)[i].submap_id) return Differs("the anchor pin order");
  }
  auto poses_a = source.NewestPoseSet();
  auto poses_b = dest.NewestPoseSet();
  if (!poses_a.ok() || !poses_b.ok() || poses_a->poses.size() != poses_b->poses.size()) {
    return Differs("the pose set");
  }
  for (size_t i = 0; i < poses_a->poses.size(); ++i) {
    const storage::OptimisedPose& a = poses_a->poses[i];
    const storage::OptimisedPose& b = poses_b->poses[i];
    if (a.submap_id != b.submap_id || a.submap_version != b.submap_version ||
        a.component_id != b.component_id || a.T_component_submap != b.T_component_submap) {
      return Differs(absl::StrCat("the optimised pose of submap '", a.submap_id, "'"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<AtlasCopyReport> CopyAtlas(storage::AtlasDb& source, storage::AtlasDb& dest) {
  auto dest_counts = dest.CountAll();
  if (!dest_counts.ok()) return Context(dest_counts.status(), "count the destination");
  if (dest_counts->versions != 0 || dest_counts->edges != 0) {
    return absl::FailedPreconditionError(absl::StrCat(
        "copy atlas: the destination already holds ", dest_counts->versions,
        " submap versions and ", dest_counts->edges, " edges; copy into an empty database"));
  }
  AtlasCopyReport report;
  ATLAS_COPY_RETURN_IF_ERROR(CopySubmaps(source, dest, report));
  ATLAS_COPY_RETURN_IF_ERROR(CopyEdges(source, dest, report));
  ATLAS_COPY_RETURN_IF_ERROR(CopyPinsPosesJobs(source, dest, report));
  return report;
}

absl::Status VerifyAtlasCopy(storage::AtlasDb& source, storage::AtlasDb& dest,
                             const std::map<int64_t, int64_t>& edge_ids) {
  auto a = source.CountAll();
  auto b = dest.CountAll();
  if (!a.ok()) return a.status();
  if (!b.ok()) return b.status();
  if (a->submaps != b->submaps || a->versions != b->versions || a->edges != b->edges ||
      a->jobs_active != b->jobs_active) {
    return Differs(absl::StrCat("counts: ", a->submaps, "/", a->versions, "/", a->edges, "/",
                                a->jobs_active, " submaps/versions/edges/active jobs, the copy ",
                                b->submaps, "/", b->versions, "/", b->edges, "/", b->jobs_active));
  }
  ATLAS_COPY_RETURN_IF_ERROR(VerifySubmaps(source, dest));
  return VerifyEdgesPinsPoses(source, dest, edge_ids);
}

}  // namespace atlas::server
