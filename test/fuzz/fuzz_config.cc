// libFuzzer target: any text as atlasd's YAML config file, parsed over the defaults and
// validated as at start-up. A refusal must name what was wrong; a config that validates must
// have a listen address that parses and values inside the documented ranges.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "atlas/server/config.h"

namespace {

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "fuzz_config: %s\n", what);
  std::abort();
}

void CheckValid(const atlas::server::ServerConfig& config) {
  if (!atlas::server::ParseHostPort(config.listen).ok()) Fail("valid config, bad listen");
  if (config.db.empty()) Fail("valid config, empty db");
  if (config.workers < 0 || config.queue_capacity < 1) Fail("valid config, bad counts");
  if (config.max_upload_bytes < 1) Fail("valid config, max_upload_bytes < 1");
  if (!std::isfinite(config.shutdown_grace_seconds) || config.shutdown_grace_seconds < 0) {
    Fail("valid config, bad shutdown_grace_seconds");
  }
  if (atlas::server::EffectiveWorkers(config) < 1) Fail("valid config, no workers");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto config = atlas::server::ParseConfigYaml(text, atlas::server::ServerConfig{});
  if (!config.ok()) {
    if (config.status().message().empty()) Fail("parse refused without a message");
    return 0;
  }
  const absl::Status valid = atlas::server::ValidateConfig(*config);
  if (!valid.ok()) {
    if (valid.message().empty()) Fail("validation refused without a message");
    return 0;
  }
  CheckValid(*config);
  return 0;
}
