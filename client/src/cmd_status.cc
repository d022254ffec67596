// atlasctl status [--json]: grpc.health.v1 Check, then GetStatus.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.h"

namespace atlas::client {
namespace {

// The nodes of a PostgreSQL atlas with the jobs each holds (nothing for the only atlasd).
nlohmann::json NodesJson(const v1::GetStatusResponse& s) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const v1::NodeStatus& node : s.nodes()) {
    nlohmann::json jobs = nlohmann::json::array();
    for (const v1::Job& job : node.jobs()) {
      jobs.push_back({{"job_id", job.job_id()},
                      {"submap_id", job.submap_id()},
                      {"stage", job.stage()},
                      {"lease_expiry_unix_ms", job.lease_expiry_unix_ms()}});
    }
    nodes.push_back({{"node_id", node.node_id()},
                     {"host", node.host()},
                     {"pid", node.pid()},
                     {"address", node.address()},
                     {"started_unix_ms", node.started_unix_ms()},
                     {"heartbeat_unix_ms", node.heartbeat_unix_ms()},
                     {"alive", node.alive()},
                     {"jobs", jobs}});
  }
  return nodes;
}

void PrintNodes(const v1::GetStatusResponse& s, int64_t now_ms) {
  if (s.node_id().empty()) return;
  std::cout << "node:       " << s.node_id() << " (job leases " << s.job_lease_ms() / 1000.0
            << " s)\n";
  for (const v1::NodeStatus& node : s.nodes()) {
    std::cout << "  node " << node.node_id() << " at " << node.address() << ": "
              << (node.alive() ? "alive" : "silent") << ", heartbeat "
              << (now_ms - node.heartbeat_unix_ms()) / 1000.0 << " s ago, " << node.jobs_size()
              << " job(s)\n";
    for (const v1::Job& job : node.jobs()) {
      std::cout << "    job " << job.job_id() << " " << job.submap_id() << " [" << job.stage()
                << "] lease " << (job.lease_expiry_unix_ms() - now_ms) / 1000.0 << " s left\n";
    }
  }
}

int RunStatus(const GlobalOptions& globals, bool json) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<HealthState> health = client->CheckHealth();
  // A server without the standard health service still answers GetStatus; say so, do not fail.
  std::string serving;
  if (health.ok()) {
    serving = HealthStateName(*health);
  } else if (health.status().code() == absl::StatusCode::kUnimplemented) {
    serving = "UNKNOWN (no health service)";
  } else {
    return ReportError("status", health.status());
  }
  absl::StatusOr<v1::GetStatusResponse> s = client->GetStatus();
  if (!s.ok()) return ReportError("status", s.status());
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  const double uptime_s = s->started_unix_ms() > 0 ? (now_ms - s->started_unix_ms()) / 1000.0 : 0;
  if (json) {
    nlohmann::json root = {{"serving", serving},
                           {"version", s->version()},
                           {"submaps", s->submap_count()},
                           {"edges", s->edge_count()},
                           {"components", s->component_count()},
                           {"queued_jobs", s->queued_jobs()},
                           {"running_jobs", s->running_jobs()},
                           {"worker_threads", s->worker_threads()},
                           {"cache_bytes", s->cache_bytes()},
                           {"cache_capacity_bytes", s->cache_capacity_bytes()},
                           {"started_unix_ms", s->started_unix_ms()},
                           {"uptime_seconds", uptime_s}};
    if (!s->node_id().empty()) {
      root["node_id"] = s->node_id();
      root["job_lease_ms"] = s->job_lease_ms();
      root["nodes"] = NodesJson(*s);
    }
    std::cout << root.dump(2) << std::endl;
  } else {
    std::cout << "server:     " << globals.server << "\n"
              << "health:     " << serving << "\n"
              << "version:    " << s->version() << "\n"
              << "submaps:    " << s->submap_count() << "\n"
              << "edges:      " << s->edge_count() << "\n"
              << "components: " << s->component_count() << "\n"
              << "queue:      " << s->queued_jobs() << " queued, " << s->running_jobs()
              << " running on " << s->worker_threads() << " worker(s)\n"
              << "cache:      " << s->cache_bytes() / (1024.0 * 1024.0) << " / "
              << s->cache_capacity_bytes() / (1024.0 * 1024.0) << " MiB\n"
              << "started:    " << FormatUnixMs(s->started_unix_ms()) << " (up " << uptime_s
              << " s)" << std::endl;
    PrintNodes(*s, now_ms);
  }
  // Scripts probe with `atlasctl status`: only a serving (or health-less) server is success.
  if (health.ok() && *health != HealthState::kServing) {
    return ReportError("status", absl::UnavailableError("the health check says " + serving));
  }
  return kExitOk;
}

}  // namespace

void AddStatusCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("status", "Health check and server status");
  cmd->add_flag("--json", *json, "JSON output");
  cmd->callback([&globals, &outcome, json] { outcome.exit_code = RunStatus(globals, *json); });
}

}  // namespace atlas::client
