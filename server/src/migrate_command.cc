#include "atlas/server/migrate_command.h"

#include <CLI/CLI.hpp>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>

#include "atlas/server/atlas_copy.h"
#include "atlas/server/db_lock.h"
#include "atlas/storage/atlas_db.h"

namespace atlas::server {
namespace {

struct MigrateArgs {
  std::string from;
  std::string to;
};

// The exit code when parsing ends the command (help, bad arguments), else -1.
int ParseMigrateArgs(int argc, const char* const* argv, MigrateArgs& args, std::ostream& out,
                     std::ostream& err) {
  CLI::App app{"atlasd migrate: copy an atlas between databases and verify the copy",
               "atlasd migrate"};
  app.add_option("--from", args.from, "source: SQLite file or postgresql://USER@HOST:PORT/DBNAME")
      ->required();
  app.add_option("--to", args.to, "destination (empty): SQLite file or postgresql:// URL")
      ->required();
  try {
    app.parse(argc - 1, argv + 1);
  } catch (const CLI::ParseError& e) {
    return app.exit(e, out, err);
  }
  for (const std::string* path : {&args.from, &args.to}) {
    const absl::Status checked = storage::AtlasDb::CheckPath(*path);
    if (!checked.ok()) {
      err << "atlasd migrate: " << checked.message() << "\n";
      return 2;
    }
  }
  if (args.from == args.to) {
    err << "atlasd migrate: --from and --to name the same database\n";
    return 2;
  }
  return -1;
}

void PrintReport(const AtlasCopyReport& report, std::ostream& out) {
  out << "migrate: copied " << report.robots << " robots, " << report.submaps << " submaps ("
      << report.versions << " versions, " << report.blob_bytes << " blob bytes), " << report.edges
      << " edges, " << report.anchor_pins << " anchor pins, " << report.poses
      << " optimised poses; " << report.jobs_requeued << " active jobs queued again, "
      << report.jobs_left_behind << " finished jobs not copied\n"
      << "migrate: verified: counts, every version's record and blob SHA-256, every edge, the "
         "pins and the pose set match\n";
}

}  // namespace

bool IsMigrateCommand(int argc, const char* const* argv) {
  return argc >= 2 && std::string_view(argv[1]) == "migrate";
}

int RunMigrateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  MigrateArgs args;
  if (const int code = ParseMigrateArgs(argc, argv, args, out, err); code >= 0) return code;
  // An atlasd serving the SQLite source holds this lock: copying under it would miss its writes.
  auto lock = DbLock::Acquire(args.from);
  if (!lock.ok()) {
    err << "atlasd migrate: " << lock.status().message() << "; stop it first\n";
    return 1;
  }
  storage::AtlasDb::Params source_params;
  source_params.path = args.from;
  // A PostgreSQL source served by an atlasd node is refused too.
  source_params.serving = storage::AtlasDb::Params::Serving::kExclusive;
  auto source = storage::AtlasDb::Open(source_params);
  if (!source.ok()) {
    err << "atlasd migrate: cannot open the source: " << source.status().message() << "\n";
    return 1;
  }
  auto dest = storage::AtlasDb::Open(storage::AtlasDb::Params{args.to});
  if (!dest.ok()) {
    err << "atlasd migrate: cannot open the destination: " << dest.status().message() << "\n";
    return 1;
  }
  auto report = CopyAtlas(**source, **dest);
  if (!report.ok()) {
    err << "atlasd migrate: " << report.status().message() << "\n";
    return 1;
  }
  const absl::Status verified = VerifyAtlasCopy(**source, **dest, report->edge_ids);
  if (!verified.ok()) {
    err << "atlasd migrate: " << verified.message() << "\n";
    return 1;
  }
  PrintReport(*report, out);
  return 0;
}

}  // namespace atlas::server
