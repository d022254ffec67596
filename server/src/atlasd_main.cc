// atlasd: the octoatlas map server. Reads its configuration (defaults, --config FILE, flags),
// serves until SIGINT or SIGTERM, then shuts down gracefully and exits 0.
#include <signal.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <system_error>

#include "atlas/server/atlas_server.h"
#include "atlas/server/config.h"
#include "atlas/server/migrate_command.h"
#include "atlas/storage/atlas_db.h"

namespace {

// Written to a temporary name first, so a reader never sees half an address.
bool WritePortFile(const std::string& path, const std::string& address) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) return false;
    out << address << "\n";
    if (!out.flush()) return false;
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  return !error;
}

}  // namespace

int main(int argc, char** argv) {
  if (atlas::server::IsMigrateCommand(argc, argv)) {
    return atlas::server::RunMigrateCommand(argc, argv, std::cout, std::cerr);
  }
  const atlas::server::CommandLine command_line = atlas::server::ParseCommandLine(argc, argv);
  if (command_line.exit_code) {
    (*command_line.exit_code == 0 ? std::cout : std::cerr) << command_line.exit_message;
    return *command_line.exit_code;
  }
  const atlas::server::ServerConfig& config = command_line.config;

  auto logger =
      std::make_shared<spdlog::logger>("atlasd", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e level=%l %v");
  logger->set_level(spdlog::level::from_str(config.log_level));
  logger->flush_on(spdlog::level::info);

  if (config.db != ":memory:" && !atlas::storage::AtlasDb::IsPostgresUrl(config.db)) {
    const std::filesystem::path parent = std::filesystem::path(config.db).parent_path();
    std::error_code error;
    if (!parent.empty()) std::filesystem::create_directories(parent, error);
    if (error) {
      std::cerr << "atlasd: cannot create directory " << parent << ": " << error.message() << "\n";
      return 1;
    }
  }

  // Block the stop signals before any thread starts, so every thread inherits the mask and the
  // main thread alone receives them through sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto server = atlas::server::AtlasServer::Start(config, logger);
  if (!server.ok()) {
    std::cerr << "atlasd: " << server.status().message() << std::endl;
    return 1;
  }
  std::cout << "atlasd listening on " << (*server)->address() << std::endl;
  if (!command_line.port_file.empty() &&
      !WritePortFile(command_line.port_file, (*server)->address())) {
    std::cerr << "atlasd: cannot write port file " << command_line.port_file << std::endl;
    (*server)->Shutdown();
    return 1;
  }

  int received = 0;
  sigwait(&stop_signals, &received);
  logger->info("event=signal signal={}", received == SIGINT ? "SIGINT" : "SIGTERM");
  (*server)->Shutdown();
  return 0;
}
