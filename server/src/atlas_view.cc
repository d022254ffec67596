#include "atlas/server/atlas_view.h"

#include "atlas/storage/atlas_db.h"

namespace atlas::server {

AtlasView::AtlasView() : model_(std::make_shared<const GraphModel>()) {}

absl::Status AtlasView::Refresh(storage::AtlasDb& db) {
  auto submaps = db.ListLatestSubmaps();
  if (!submaps.ok()) return submaps.status();
  auto edges = db.ListEdges();
  if (!edges.ok()) return edges.status();
  // Built outside the lock: readers keep the previous model until the new one is whole.
  auto model =
      std::make_shared<const GraphModel>(BuildGraphModel(std::move(*submaps), std::move(*edges)));
  std::lock_guard<std::mutex> lock(mutex_);
  model_ = std::move(model);
  return absl::OkStatus();
}

std::shared_ptr<const GraphModel> AtlasView::Snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return model_;
}

}  // namespace atlas::server
