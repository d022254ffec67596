// The two atlas backends as the tests and benchmarks that run a real atlasd see them: a fresh,
// empty atlas on either (an SQLite file in a folder of the caller's, or a new database on the
// binary's own throw-away PostgreSQL server, test/pg) and the atlasd flags that go with it; and
// the temporary folder such a test keeps its atlasd logs in.
//
// Thread safety: NOT thread-safe (the PostgreSQL server helper is not); use from one thread.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace atlas::integration {

enum class Backend { kSqlite, kPostgres };

// "SQLite" or "PostgreSQL", for messages and benchmark labels.
std::string BackendName(Backend backend);

// The --db value of a fresh atlas: `dir`/`name`.db on SQLite, a new empty database on the
// shared PostgreSQL test server (started on first use; its error when it cannot start).
absl::StatusOr<std::string> FreshAtlas(Backend backend, const std::string& dir,
                                       const std::string& name);

// Short job leases (2 s, renewed every 0.5 s): a killed PostgreSQL node's jobs are taken over
// within seconds instead of the default 30 s. Only for atlasd nodes on PostgreSQL.
std::vector<std::string> ShortLeaseFlags();

// The atlasd flags for a node on `backend` serving `db` on 127.0.0.1:0 with `workers` workers
// (short leases on PostgreSQL).
std::vector<std::string> NodeFlags(Backend backend, const std::string& db, int workers);

// A fresh folder under the system's temporary directory, named `prefix`_XXXXXX; "" on failure.
std::string MakeTempDir(const std::string& prefix);

// At the end of a test: removes `dir`, or keeps it and says where when the test has failed, so
// that its atlasd logs can be read.
void RemoveUnlessFailed(const std::string& dir);

}  // namespace atlas::integration
