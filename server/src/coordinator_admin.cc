// The coordinator's admin methods: inspect and correct edges, link submaps by hand, queue a
// realignment, pin an anchor. Each change is stored and published in one locked step.
#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "atlas/server/coordinator.h"
#include "atlas/server/edge_information.h"
#include "atlas/server/edge_quality.h"
#include "atlas/server/id_check.h"

namespace atlas::server {
namespace {

absl::Status CheckEdgeId(int64_t edge_id) {
  if (edge_id <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("edge_id must be positive, got ", edge_id));
  }
  return absl::OkStatus();
}

absl::Status SubmapNotFound(const std::string& submap_id) {
  return absl::NotFoundError(absl::StrCat("submap '", submap_id, "' not found"));
}

// NOT_FOUND naming every end of a would-be edge that is not stored.
absl::Status CheckEndsExist(storage::AtlasDb& db, const std::string& from, const std::string& to) {
  struct End {
    const char* role;
    const std::string* id;
  };
  std::vector<std::string> missing;
  for (const End& end : {End{"from", &from}, End{"to", &to}}) {
    auto stored = db.GetSubmap(*end.id);
    if (absl::IsNotFound(stored.status())) {
      missing.push_back(absl::StrCat(end.role, " submap '", *end.id, "'"));
    } else if (!stored.ok()) {
      return stored.status();
    }
  }
  if (missing.empty()) return absl::OkStatus();
  return absl::NotFoundError(absl::StrCat(absl::StrJoin(missing, " and "), " not found"));
}

}  // namespace

absl::StatusOr<std::vector<storage::EdgeRecord>> Coordinator::ListEdges(
    const std::string& submap_id) {
  auto graph = Graph();
  if (!graph.ok()) return graph.status();
  if (submap_id.empty()) return (*graph)->edges;
  if (auto status = CheckId(submap_id, "submap_id"); !status.ok()) return status;
  if ((*graph)->FindNode(submap_id) == nullptr) return SubmapNotFound(submap_id);
  std::vector<storage::EdgeRecord> touching;
  for (const storage::EdgeRecord& edge : (*graph)->edges) {
    if (edge.from_submap_id == submap_id || edge.to_submap_id == submap_id) {
      touching.push_back(edge);
    }
  }
  return touching;
}

absl::StatusOr<storage::EdgeRecord> Coordinator::ChangeEdge(
    int64_t edge_id,
    const std::function<absl::Status(storage::AtlasDb&, const storage::EdgeRecord&)>& change) {
  if (auto status = CheckEdgeId(edge_id); !status.ok()) return status;
  return db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::EdgeRecord> {
    auto edge = db.GetEdge(edge_id);
    if (!edge.ok()) return edge.status();
    if (auto status = change(db, *edge); !status.ok()) return status;
    auto changed = db.GetEdge(edge_id);
    if (changed.ok()) RefreshView(db);
    return changed;
  });
}

absl::StatusOr<storage::EdgeRecord> Coordinator::RejectEdge(int64_t edge_id) {
  auto rejected = ChangeEdge(edge_id, [](storage::AtlasDb& db, const storage::EdgeRecord& edge) {
    return db.SetEdgeStatus(edge.edge_id, storage::EdgeStatus::kRejected);
  });
  if (rejected.ok()) {
    logger_->info("event=edge_rejected edge_id={} from={} to={} method={}", edge_id,
                  rejected->from_submap_id, rejected->to_submap_id, rejected->method);
  }
  return rejected;
}

absl::StatusOr<storage::EdgeRecord> Coordinator::PinEdge(int64_t edge_id) {
  auto pinned = ChangeEdge(edge_id, [](storage::AtlasDb& db, const storage::EdgeRecord& edge) {
    if (!storage::IsUsable(edge.status)) {
      return absl::FailedPreconditionError(
          absl::StrCat("edge ", edge.edge_id, " is ",
                       edge.status == storage::EdgeStatus::kRejected ? "rejected" : "superseded",
                       " and not used; pinning protects only edges in use"));
    }
    return db.SetEdgePinned(edge.edge_id, true);
  });
  if (pinned.ok()) {
    logger_->info("event=edge_pinned edge_id={} from={} to={}", edge_id, pinned->from_submap_id,
                  pinned->to_submap_id);
  }
  return pinned;
}

absl::StatusOr<storage::EdgeRecord> Coordinator::LinkSubmaps(const std::string& from_submap_id,
                                                             const std::string& to_submap_id,
                                                             const Eigen::Matrix4d& T_from_to) {
  if (auto status = CheckId(from_submap_id, "from_submap_id"); !status.ok()) return status;
  if (auto status = CheckId(to_submap_id, "to_submap_id"); !status.ok()) return status;
  if (from_submap_id == to_submap_id) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot link submap '", from_submap_id, "' to itself"));
  }
  if (!alignment::IsRigidTransform(T_from_to)) {
    return absl::InvalidArgumentError("t_from_to is not a finite rigid transform");
  }
  storage::EdgeRecord edge;
  edge.from_submap_id = from_submap_id;
  edge.to_submap_id = to_submap_id;
  edge.T_from_to = T_from_to;
  edge.method = kManualMethod;
  edge.information = HeuristicInformation(kManualMethod);
  edge.status = storage::EdgeStatus::kAccepted;
  edge.pinned = true;
  auto stored = db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<storage::EdgeRecord> {
    if (auto status = CheckEndsExist(db, from_submap_id, to_submap_id); !status.ok()) {
      return status;
    }
    auto inserted = db.InsertEdge(edge);
    if (inserted.ok()) RefreshView(db);
    return inserted;
  });
  if (stored.ok()) {
    logger_->info("event=edge_linked edge_id={} from={} to={}", stored->edge_id, from_submap_id,
                  to_submap_id);
  }
  return stored;
}

absl::StatusOr<storage::JobRecord> Coordinator::Realign(const std::string& submap_id) {
  auto job = QueueJob(submap_id, storage::JobKind::kRealign);
  if (absl::IsNotFound(job.status())) return SubmapNotFound(submap_id);
  return job;
}

absl::StatusOr<GraphModel::ComponentInfo> Coordinator::SetAnchor(const std::string& submap_id) {
  if (auto status = CheckId(submap_id, "submap_id"); !status.ok()) return status;
  auto graph =
      db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<std::shared_ptr<const GraphModel>> {
        if (auto status = db.PinAnchor(submap_id); !status.ok()) {
          return absl::IsNotFound(status) ? SubmapNotFound(submap_id) : status;
        }
        if (auto status = view_.Refresh(db); !status.ok()) return status;
        return view_.Snapshot();
      });
  if (!graph.ok()) return graph.status();
  const GraphModel::ComponentInfo* component = (*graph)->ComponentOf(submap_id);
  if (component == nullptr) return SubmapNotFound(submap_id);
  logger_->info("event=anchor_pinned submap_id={} component_submaps={}", submap_id,
                component->submap_ids.size());
  return *component;
}

}  // namespace atlas::server
