#include "atlas/server/atlas_view.h"

#include <utility>

#include "atlas/storage/atlas_db.h"

namespace atlas::server {

AtlasView::AtlasView() : model_(std::make_shared<const GraphModel>()) {}

void AtlasView::SetChangeListener(std::function<void()> listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  listener_ = std::move(listener);
}

absl::Status AtlasView::Refresh(storage::AtlasDb& db, bool notify) {
  auto fail = [this](const absl::Status& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    stale_ = true;
    return status;
  };
  // Read before the graph: a change committed meanwhile leaves the counts behind it, so the
  // next Current() rebuilds again rather than missing it.
  storage::AtlasDb::ChangeCounts counts;
  if (track_changes_) {
    auto read = db.ReadChangeCounts();
    if (!read.ok()) return fail(read.status());
    counts = *read;
  }
  auto submaps = db.ListLatestSubmaps();
  if (!submaps.ok()) return fail(submaps.status());
  auto edges = db.ListEdges();
  if (!edges.ok()) return fail(edges.status());
  auto pins = db.ListAnchorPins();
  if (!pins.ok()) return fail(pins.status());
  auto pose_set = db.NewestPoseSet();
  if (!pose_set.ok()) return fail(pose_set.status());
  auto model = std::make_shared<const GraphModel>(
      BuildGraphModel(std::move(*submaps), std::move(*edges), *pins, *pose_set));
  std::function<void()> listener;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    model_ = std::move(model);
    ++generation_;
    stale_ = false;
    counts_ = counts;
    if (notify) listener = listener_;
  }
  if (listener) listener();
  return absl::OkStatus();
}

std::shared_ptr<const GraphModel> AtlasView::Snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_;
}

absl::StatusOr<std::shared_ptr<const GraphModel>> AtlasView::Current(LockedDb& db) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!stale_ && !track_changes_) return model_;
  }
  return db.With(
      [this](storage::AtlasDb& connection) -> absl::StatusOr<std::shared_ptr<const GraphModel>> {
        if (track_changes_) {
          auto counts = connection.ReadChangeCounts();
          if (!counts.ok()) return counts.status();
          std::lock_guard<std::mutex> lock(mutex_);
          if (!stale_ && *counts == counts_) return model_;
        }
        if (absl::Status status = Refresh(connection); !status.ok()) return status;
        return Snapshot();
      });
}

uint64_t AtlasView::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

}  // namespace atlas::server
