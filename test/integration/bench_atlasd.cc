#include "bench_atlasd.h"

#include <cstdio>
#include <cstdlib>

namespace atlas::integration {

void AbortBenchmark(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "%s: %s\n", what.c_str(), std::string(status.message()).c_str());
  std::abort();
}

std::unique_ptr<server::AtlasServer> StartBenchAtlasd(const BenchAtlasdParams& params) {
  server::ServerConfig config;
  config.listen = "127.0.0.1:0";
  config.db = params.db;
  config.log_level = "off";
  config.workers = params.workers;
  if (params.threads_per_alignment > 0) {
    config.align.threads_per_alignment = params.threads_per_alignment;
  }
  absl::StatusOr<std::unique_ptr<server::AtlasServer>> server =
      server::AtlasServer::Start(config, nullptr);
  if (!server.ok()) AbortBenchmark("start atlasd on " + params.db, server.status());
  return std::move(*server);
}

}  // namespace atlas::integration
