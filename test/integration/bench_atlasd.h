// The in-process atlasd of the end-to-end benchmarks: the real server (gRPC on 127.0.0.1:0, the
// worker pool, the aligner) on a given atlas with its logging off, and the abort a benchmark
// takes when its setup fails (it has no test to fail; the message says what broke).
//
// Thread safety: free functions; each server is as thread-safe as AtlasServer.
#pragma once

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "atlas/server/atlas_server.h"

namespace atlas::integration {

struct BenchAtlasdParams {
  std::string db;                 // SQLite path or PostgreSQL URL
  int workers = 0;                // alignment workers; 0 = as many as the cores hold
  int threads_per_alignment = 0;  // threads of one alignment; 0 = the server's default
};

// Prints "`what`: `status`" to stderr and aborts.
[[noreturn]] void AbortBenchmark(const std::string& what, const absl::Status& status);

// Starts the server; aborts the benchmark when it cannot.
std::unique_ptr<server::AtlasServer> StartBenchAtlasd(const BenchAtlasdParams& params);

}  // namespace atlas::integration
