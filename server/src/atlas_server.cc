#include "atlas/server/atlas_server.h"

#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"

namespace atlas::server {
namespace {

// TLS when configured, with client certificates required when a client CA is given.
std::shared_ptr<grpc::ServerCredentials> ListeningCredentials(const TlsConfig& tls) {
  if (!tls.enabled()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options(
      tls.requires_client_certificates()
          ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
          : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  options.pem_key_cert_pairs.push_back({tls.key_pem, tls.cert_pem});
  options.pem_root_certs = tls.client_ca_pem;
  return grpc::SslServerCredentials(options);
}

int64_t LeaseMs(const ServerConfig& config) {
  return static_cast<int64_t>(config.job_lease_seconds * 1000.0);
}

// Database parameters: on PostgreSQL this atlasd is one node of several, which share the
// serving lock that a migrate takes alone.
storage::AtlasDb::Params DbParamsFrom(const ServerConfig& config) {
  storage::AtlasDb::Params db_params;
  db_params.path = config.db;
  if (storage::AtlasDb::IsPostgresUrl(config.db)) {
    db_params.serving = storage::AtlasDb::Params::Serving::kShared;
    db_params.node_id = NewNodeId();
    db_params.job_lease_ms = LeaseMs(config);
  }
  return db_params;
}

Coordinator::Params CoordinatorParamsFrom(const ServerConfig& config, const std::string& node_id) {
  Coordinator::Params params;
  params.workers = EffectiveWorkers(config);
  params.queue_capacity = config.queue_capacity;
  params.max_upload_bytes = config.max_upload_bytes;
  params.max_total_bytes = config.max_total_bytes;
  params.cache_bytes = config.cache_bytes;
  params.region_threads = EffectiveCores(config);
  params.region_limits.max_voxels = config.region_max_voxels;
  params.region_limits.max_reply_bytes = config.region_max_reply_bytes;
  params.region_limits.max_grid_cells = config.region_max_grid_cells;
  params.prepared_cache_bytes = config.align.prepared_cache_bytes;
  params.jobs.time_budget_seconds = config.align.time_budget_seconds;
  params.jobs.max_candidates = config.align.max_candidates;
  params.jobs.threads_per_alignment = config.align.threads_per_alignment;
  params.pose_graph = config.graph;
  params.db_path = config.db;
  params.node_id = node_id;
  params.job_lease_ms = LeaseMs(config);
  params.node.renew_seconds = config.job_lease_renew_seconds;
  params.node.share_after_seconds = config.job_share_after_seconds;
  return params;
}

void LogStarted(spdlog::logger& logger, const ServerConfig& config,
                const Coordinator::Params& params, const std::string& address) {
  logger.info(
      "event=started listen={} db={} node_id={} workers={} threads_per_alignment={} "
      "align_method={} "
      "queue_capacity={} cache_bytes={} auth={} tokens={} tls={} client_certificates={}",
      address, config.db, params.node_id, params.workers, params.jobs.threads_per_alignment,
      config.align.method, params.queue_capacity, params.cache_bytes, config.auth ? "on" : "off",
      config.tokens.size(), config.tls.enabled() ? "on" : "off",
      config.tls.requires_client_certificates() ? "required" : "no");
}

}  // namespace

absl::StatusOr<std::unique_ptr<AtlasServer>> AtlasServer::Start(
    const ServerConfig& config, std::shared_ptr<spdlog::logger> logger) {
  if (auto status = ValidateConfig(config); !status.ok()) return status;
  auto host_port = ParseHostPort(config.listen);
  if (!host_port.ok()) return host_port.status();
  if (!logger) {
    logger =
        std::make_shared<spdlog::logger>("atlasd", std::make_shared<spdlog::sinks::null_sink_mt>());
  }
  // The aligner first: a bad method or parameter stops start-up before anything is opened.
  auto aligner_params = AlignerParamsFromConfig(config.align);
  if (!aligner_params.ok()) return aligner_params.status();
  auto aligner = alignment::Aligner::Create(*aligner_params);
  if (!aligner.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("config section 'align': ", aligner.status().message()));
  }
  std::unique_ptr<AtlasServer> server(new AtlasServer());
  server->config_ = config;
  server->logger_ = logger;
  if (auto status = LoadTlsFiles(&server->config_.tls); !status.ok()) return status;
  server->access_ =
      std::make_unique<AccessPolicy>(AccessPolicy::Params{config.auth, config.tokens});

  auto lock = DbLock::Acquire(config.db);
  if (!lock.ok()) return lock.status();
  server->lock_ = std::move(*lock);
  storage::AtlasDb::Params db_params = DbParamsFrom(config);
  auto db = storage::AtlasDb::Open(db_params);
  if (!db.ok()) {
    return absl::Status(db.status().code(), absl::StrCat("cannot open database ", config.db, ": ",
                                                         db.status().message()));
  }

  const Coordinator::Params params = CoordinatorParamsFrom(config, db_params.node_id);
  server->coordinator_ =
      std::make_unique<Coordinator>(params, std::move(*db), std::move(*aligner), logger);
  if (auto status = server->coordinator_->Start(); !status.ok()) return status;

  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  AtlasServiceImpl::Params service_params;
  service_params.max_concurrent_uploads = static_cast<int>(config.max_concurrent_uploads);
  service_params.max_watchers = static_cast<int>(config.max_watchers);
  server->service_ = std::make_unique<AtlasServiceImpl>(*server->coordinator_, *server->access_,
                                                        logger, now_ms, service_params);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  int selected_port = 0;
  builder.AddListeningPort(config.listen, ListeningCredentials(server->config_.tls),
                           &selected_port);
  builder.RegisterService(server->service_.get());
  // Octrees travel in 1 MiB chunks; leave room for clients that send bigger ones.
  builder.SetMaxReceiveMessageSize(16 << 20);
  server->server_ = builder.BuildAndStart();
  if (!server->server_ || selected_port == 0) {
    server->coordinator_->Shutdown(std::chrono::milliseconds(0));
    return absl::UnavailableError(absl::StrCat(
        "cannot listen on ", config.listen,
        config.tls.enabled() ? " (is tls.cert_file a PEM certificate for tls.key_file?)" : ""));
  }
  if (auto* health = server->server_->GetHealthCheckService()) health->SetServingStatus(true);
  server->port_ = selected_port;
  server->address_ = absl::StrCat(host_port->host, ":", selected_port);
  // Its destructor stops what started when joining fails.
  if (auto status = server->coordinator_->JoinCluster(server->address_); !status.ok()) {
    return status;
  }
  LogStarted(*logger, config, params, server->address_);
  return server;
}

AtlasServer::~AtlasServer() { Shutdown(); }

void AtlasServer::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  if (!server_) {  // Start() failed part-way: nothing was served
    coordinator_.reset();
    lock_.reset();
    return;
  }
  const auto grace =
      std::chrono::milliseconds(static_cast<int64_t>(config_.shutdown_grace_seconds * 1000.0));
  logger_->info("event=shutdown_begin grace_ms={}", grace.count());
  if (server_) {
    if (auto* health = server_->GetHealthCheckService()) health->SetServingStatus(false);
  }
  // Wake WatchJobs streams and end backups first so the RPC shutdown below does not wait for
  // them.
  if (coordinator_) {
    coordinator_->events().Close();
    coordinator_->StopBackups();
  }
  // One grace for both: what the RPCs leave of it goes to the running jobs.
  const auto deadline = std::chrono::steady_clock::now() + grace;
  if (server_) server_->Shutdown(std::chrono::system_clock::now() + grace);
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  if (coordinator_) coordinator_->Shutdown(std::max(left, std::chrono::milliseconds(0)));
  if (server_) server_->Wait();
  coordinator_.reset();
  lock_.reset();
  logger_->info("event=shutdown_done");
}

}  // namespace atlas::server
