// The clients of the load generator: robots uploading real submaps, region queriers and job
// watchers, each on its own channel to a running atlasd, each bounded by a deadline (and robots
// by a count). Each client fills its own OpStats, so they share nothing while they run.
//
// Thread safety: each Run* call is independent; LoadParams is read only.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "atlas/alignment/box.h"

namespace atlas::bench {

struct LoadParams {
  std::string target;                          // HOST:PORT of atlasd (loopback)
  std::chrono::steady_clock::time_point stop;  // every client stops by then
  int max_uploads_per_robot = 40;              // count bound of each robot
  std::vector<std::string> submaps;            // .bt bytes of real submaps, cycled by robots
  std::string reference_id;                    // submap whose frame the queries use
  alignment::Box query_box;                    // in the reference's frame, metres
  double rpc_timeout_seconds = 60.0;           // deadline of each call, s
};

struct OpStats {
  std::vector<double> latencies_ms;   // successful calls
  int resource_exhausted = 0;         // deliberate refusals under overload
  std::map<std::string, int> errors;  // any other failure, by status code name
  uint64_t events = 0;                // job updates received (watchers)
};

// Uploads one submap after another (the first of unknown pose, then odometry hints) until the
// deadline or max_uploads_per_robot; a RESOURCE_EXHAUSTED refusal backs off 100 ms and goes on.
OpStats RunRobot(const LoadParams& params, int robot);
// Queries the region box in the reference's frame, one query after another, until the deadline.
OpStats RunQuerier(const LoadParams& params);
// Watches every job from now until the deadline; counts the updates.
OpStats RunWatcher(const LoadParams& params);

}  // namespace atlas::bench
