#include "atlas/server/graph_optimizer.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <sstream>

namespace atlas::server {
namespace {

// Everything a component's optimisation depends on, as text: equal text, equal result.
std::string InputsOf(const GraphModel& model, const GraphModel::ComponentInfo& component) {
  std::ostringstream inputs;
  inputs.precision(17);
  inputs << component.anchor_submap_id << '|';
  for (const std::string& id : component.submap_ids) {
    inputs << id << '@' << model.FindNode(id)->submap.version << ',';
  }
  for (const storage::EdgeRecord& edge : model.edges) {
    if (!storage::IsUsable(edge.status)) continue;
    const GraphModel::Node* from = model.FindNode(edge.from_submap_id);
    if (from == nullptr || from->component_id != component.component_id) continue;
    inputs << '|' << edge.edge_id << ':' << static_cast<int>(edge.status) << ':' << edge.pinned;
  }
  return inputs.str();
}

// FNV-1a: a fingerprint that stays the same across builds and restarts.
int64_t Fingerprint(const std::string& text) {
  uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return static_cast<int64_t>(hash);
}

// The stored optimisation of `component` as the model read it (poses and its suspects).
ComponentPoses StoredResult(const GraphModel& model, const GraphModel::ComponentInfo& component) {
  ComponentPoses stored;
  for (const std::string& id : component.submap_ids) {
    const GraphModel::Node* node = model.FindNode(id);
    stored.poses.push_back({id, node->submap.version, component.component_id,
                            node->T_component_submap.matrix(), component.optimised_inputs_hash});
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
  std::map<std::string, ComponentResult> results;
  uint64_t optimised = 0;
  for (const GraphModel::ComponentInfo& component : model->components) {
    std::string inputs = InputsOf(*model, component);
    const int64_t fingerprint = Fingerprint(inputs);
    const auto last = last_.find(component.component_id);
    if (last != last_.end() && last->second.inputs == inputs && component.poses_optimised) {
      results.emplace(component.component_id, last->second);
      continue;
    }
    // After a restart the stored set stands when it was made from the same inputs.
    if (component.poses_optimised && component.optimised_inputs_hash == fingerprint) {
      results[component.component_id] = {std::move(inputs), StoredResult(*model, component)};
      continue;
    }
    auto poses = OptimiseComponent(*model, component, params_, [this] { return stopped_.load(); });
    if (!poses.ok()) return false;  // stopped
    for (storage::OptimisedPose& pose : poses->poses) pose.inputs_hash = fingerprint;
    results[component.component_id] = {std::move(inputs), std::move(*poses)};
    ++optimised;
  }
  // Nothing new: keep the stored set (a vanished component's entries match no component).
  if (optimised == 0) {
    last_ = std::move(results);
    return true;
  }
  storage::PoseSet set;
  for (const auto& [id, component] : results) {
    set.poses.insert(set.poses.end(), component.result.poses.begin(), component.result.poses.end());
    set.suspects.insert(set.suspects.end(), component.result.suspects.begin(),
                        component.result.suspects.end());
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
  last_ = std::move(results);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  logger_->info(
      "event=poses_optimised pose_version={} components={} optimised={} suspects={} "
      "seconds={:.3f}",
      *version, last_.size(), optimised, set.suspects.size(), seconds);
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.runs;
  stats_.components_optimised += optimised;
  stats_.pose_version = *version;
  stats_.last_run_seconds = seconds;
  return true;
}

}  // namespace atlas::server
