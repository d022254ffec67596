// The whole atlasd minus main(): locks and opens the database, queues again the work a previous
// run left, and serves AtlasService (behind its access policy) plus gRPC's standard health
// service on the configured address, with TLS when configured. Used by atlasd and by in-process
// tests (listen on 127.0.0.1:0).
//
// Thread safety: Start() once; address()/coordinator() from any thread; Shutdown() from one
// thread (idempotent).
#pragma once

#include <grpcpp/server.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "atlas/server/access_policy.h"
#include "atlas/server/atlas_service.h"
#include "atlas/server/config.h"
#include "atlas/server/coordinator.h"
#include "atlas/server/db_lock.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

class AtlasServer {
 public:
  // `logger` may be null (logs dropped). Errors: FAILED_PRECONDITION when another atlasd holds
  // the database, the database's own error when it cannot be opened, UNAVAILABLE when the
  // address cannot be bound (or the TLS certificate and key do not load), INVALID_ARGUMENT for
  // an invalid config, NOT_FOUND for a TLS file that cannot be read.
  static absl::StatusOr<std::unique_ptr<AtlasServer>> Start(const ServerConfig& config,
                                                            std::shared_ptr<spdlog::logger> logger);
  ~AtlasServer();  // Shutdown()

  // HOST:PORT actually bound (port 0 resolved).
  const std::string& address() const { return address_; }
  int port() const { return port_; }
  Coordinator& coordinator() { return *coordinator_; }

  // Health NOT_SERVING, stop accepting RPCs (in-flight ones get the grace time), finish or
  // requeue running jobs within the grace time, release the database.
  void Shutdown();

 private:
  AtlasServer() = default;

  ServerConfig config_;
  std::shared_ptr<spdlog::logger> logger_;
  std::unique_ptr<AccessPolicy> access_;
  std::unique_ptr<DbLock> lock_;
  std::unique_ptr<Coordinator> coordinator_;
  std::unique_ptr<AtlasServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  int port_ = 0;
  bool shut_down_ = false;
};

}  // namespace atlas::server
