// Coordinator: joining the other atlasd nodes of a PostgreSQL atlas.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <string>

#include "absl/strings/str_cat.h"
#include "atlas/server/coordinator.h"

namespace atlas::server {
absl::Status Coordinator::JoinCluster(const std::string& address) {
  if (params_.node_id.empty() || keeper_) return absl::OkStatus();
  // The keeper's own connection: its renewals never wait behind the shared one.
  storage::AtlasDb::Params db_params;
  db_params.path = params_.db_path;
  db_params.node_id = params_.node_id;
  db_params.job_lease_ms = params_.job_lease_ms;
  auto db = storage::AtlasDb::Open(db_params);
  if (!db.ok()) {
    return absl::Status(db.status().code(),
                        absl::StrCat("node connection: ", db.status().message()));
  }
  storage::NodeRecord self;
  self.node_id = params_.node_id;
  self.host = HostName();
  self.pid = ::getpid();
  self.address = address;
  NodeKeeper::Callbacks callbacks;
  callbacks.taken = [this](const storage::JobRecord& job) {
    events_.Publish(job);
    Enqueue(job.job_id, /*reserved=*/false);
  };
  callbacks.changed = [this](const storage::JobRecord& job) { events_.Publish(job); };
  callbacks.idle_workers = [this] { return pool_.threads() - pool_.in_flight(); };
  keeper_ = std::make_unique<NodeKeeper>(params_.node, std::move(*db), std::move(self),
                                         std::move(callbacks), logger_);
  if (absl::Status status = keeper_->Start(); !status.ok()) {
    keeper_.reset();
    return status;
  }
  logger_->info("event=node_joined node_id={} address={} lease_ms={}", params_.node_id, address,
                params_.job_lease_ms);
  return absl::OkStatus();
}

}  // namespace atlas::server
