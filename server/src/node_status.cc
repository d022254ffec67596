#include "atlas/server/node_status.h"

#include <map>
#include <string>

#include "atlas/server/conversions.h"

namespace atlas::server {

void FillNodeStatus(const Coordinator::StatusSnapshot& status, int64_t now_unix_ms,
                    v1::GetStatusResponse& response) {
  if (status.node_id.empty()) return;
  response.set_node_id(status.node_id);
  response.set_job_lease_ms(status.job_lease_ms);
  std::map<std::string, v1::NodeStatus*> by_id;
  for (const storage::NodeRecord& node : status.nodes) {
    v1::NodeStatus* out = response.add_nodes();
    out->set_node_id(node.node_id);
    out->set_host(node.host);
    out->set_pid(node.pid);
    out->set_address(node.address);
    out->set_started_unix_ms(node.started_unix_ms);
    out->set_heartbeat_unix_ms(node.heartbeat_unix_ms);
    out->set_alive(now_unix_ms - node.heartbeat_unix_ms < status.job_lease_ms);
    by_id[node.node_id] = out;
  }
  for (const storage::JobRecord& job : status.active_jobs) {
    const auto holder = by_id.find(job.owner_node);
    if (holder != by_id.end()) *holder->second->add_jobs() = JobToProto(job);
  }
}

}  // namespace atlas::server
