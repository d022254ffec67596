// `atlasd migrate --from DB --to DB`: copies an atlas between databases (an SQLite file and a
// PostgreSQL URL, either way), verifies the copy and reports what it copied. The source must not
// be served meanwhile: an SQLite source is locked as atlasd locks it, so a running atlasd on it
// makes the command refuse.
//
// Thread safety: runs on the calling thread; call once per process.
#pragma once

#include <ostream>

namespace atlas::server {

// True when the arguments ask for the migrate subcommand (argv[1] == "migrate").
bool IsMigrateCommand(int argc, const char* const* argv);

// Runs the subcommand (argv[0] the program, argv[1] "migrate"); the exit code: 0 copied and
// verified, 1 the copy or its check failed, 2 bad arguments. The report goes to `out`, errors
// to `err`.
int RunMigrateCommand(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace atlas::server
