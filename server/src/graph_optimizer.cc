#include "atlas/server/graph_optimizer.h"

#include <spdlog/spdlog.h>

#include <chrono>

namespace atlas::server {
namespace {

// The stored optimisation of `component` as the model read it (poses and its suspects).
ComponentPoses StoredResult(const GraphModel& model, const GraphModel::ComponentInfo& component) {
  ComponentPoses stored;
  for (const std::string& id : component.submap_ids) {
    const GraphModel::Node* node = model.FindNode(id);
    stored.poses.push_back({id, node->submap.version, component.component_id,
                            node->T_component_submap.matrix(), component.inputs_fingerprint});
  }
  for (const storage::EdgeRecord& edge : model.edges) {
    const storage::SuspectEdge* suspect = model.SuspectOf(edge.edge_id);
    const GraphModel::Node* from = model.FindNode(edge.from_submap_id);
    if (suspect != nullptr && from != nullptr && from->component_id == component.component_id) {
      stored.suspects.push_back(*suspect);
    }
  }
  return stored;
}

}  // namespace

GraphOptimizer::GraphOptimizer(const PoseGraphParams& params, LockedDb& db, AtlasView& view,
                               WorkerPool& pool, std::shared_ptr<spdlog::logger> logger)
    : params_(params), db_(db), view_(view), pool_(pool), logger_(std::move(logger)) {}

void GraphOptimizer::Request() {
  std::lock_guard<std::mutex> lock(mutex_);
  dirty_ = true;
  if (scheduled_ || stopped_) return;
  scheduled_ = true;
  pool_.SubmitUnbounded([this] { RunUntilClean(); },
                        [this](std::string_view what) {
                          logger_->error("event=pose_optimisation_failed error=\"{}\"", what);
                          std::lock_guard<std::mutex> lock(mutex_);
                          scheduled_ = false;
                        });
}

void GraphOptimizer::Stop() { stopped_ = true; }

GraphOptimizer::Stats GraphOptimizer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void GraphOptimizer::RunUntilClean() {
  while (true) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!dirty_ || stopped_) {
        scheduled_ = false;
        return;
      }
      dirty_ = false;
    }
    if (!RunOnce()) {
      std::lock_guard<std::mutex> lock(mutex_);
      scheduled_ = false;
      return;
    }
  }
}

bool GraphOptimizer::RunOnce() {
  const auto started = std::chrono::steady_clock::now();
  const std::shared_ptr<const GraphModel> model = view_.Snapshot();
  std::map<std::string, ComponentPoses> results;
  uint64_t optimised = 0;
  for (const GraphModel::ComponentInfo& component : model->components) {
    // The model took the stored poses only if they were made from the component's inputs.
    if (component.poses_optimised) {
      results[component.component_id] = StoredResult(*model, component);
      continue;
    }
    auto poses = OptimiseComponent(*model, component, params_, [this] { return stopped_.load(); });
    if (!poses.ok()) return false;  // stopped
    results[component.component_id] = std::move(*poses);
    ++optimised;
  }
  // Nothing new: keep the stored set (a vanished component's entries match no component).
  if (optimised == 0) return true;
  storage::PoseSet set;
  for (const auto& [id, component] : results) {
    set.poses.insert(set.poses.end(), component.poses.begin(), component.poses.end());
    set.suspects.insert(set.suspects.end(), component.suspects.begin(), component.suspects.end());
  }
  auto version = db_.With([&](storage::AtlasDb& db) -> absl::StatusOr<int64_t> {
    auto stored = db.StorePoseSet(set);
    if (!stored.ok()) return stored;
    if (auto status = view_.Refresh(db, /*notify=*/false); !status.ok()) return status;
    return stored;
  });
  if (!version.ok()) {
    logger_->error("event=pose_set_store_failed error=\"{}\"",
                   std::string(version.status().message()));
    return false;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  logger_->info(
      "event=poses_optimised pose_version={} components={} optimised={} suspects={} "
      "seconds={:.3f}",
      *version, results.size(), optimised, set.suspects.size(), seconds);
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.runs;
  stats_.components_optimised += optimised;
  stats_.pose_version = *version;
  stats_.last_run_seconds = seconds;
  return true;
}

}  // namespace atlas::server
