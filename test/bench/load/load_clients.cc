#include "load_clients.h"

#include <sstream>
#include <thread>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "atlas/client/atlas_client.h"

namespace atlas::bench {
namespace {

using Clock = std::chrono::steady_clock;

client::AtlasClient MakeClient(const LoadParams& params) {
  client::AtlasClientParams client_params;
  client_params.target = params.target;
  client_params.rpc_timeout_seconds = params.rpc_timeout_seconds;
  return client::AtlasClient(client_params);
}

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void Count(const absl::Status& status, OpStats& stats) {
  if (absl::IsResourceExhausted(status)) {
    ++stats.resource_exhausted;
  } else {
    ++stats.errors[absl::StatusCodeToString(status.code())];
  }
}

void SetOdometryHint(int k, v1::PoseHint* hint) {
  v1::Matrix4* m = hint->mutable_odometry()->mutable_t_odom_submap();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      m->add_m(row == 0 && col == 3 ? 6.0 * k : (row == col ? 1.0 : 0.0));
    }
  }
}

}  // namespace

OpStats RunRobot(const LoadParams& params, int robot) {
  client::AtlasClient client = MakeClient(params);
  OpStats stats;
  for (int k = 0; k < params.max_uploads_per_robot && Clock::now() < params.stop; ++k) {
    v1::UploadHeader header;
    header.set_robot_id(absl::StrCat("load-robot", robot));
    header.set_submap_id(absl::StrCat("load-r", robot, "-s", k));
    header.set_format(v1::OCTREE_FORMAT_BT);
    const std::string& bytes = params.submaps[(robot + k) % params.submaps.size()];
    header.set_total_bytes(bytes.size());
    if (k == 0) {
      header.mutable_pose()->mutable_unknown();
    } else {
      SetOdometryHint(k, header.mutable_pose());
    }
    std::istringstream in(bytes);
    const Clock::time_point start = Clock::now();
    auto response = client.UploadSubmap(header, in);
    if (response.ok()) {
      stats.latencies_ms.push_back(MillisecondsSince(start));
      continue;
    }
    Count(response.status(), stats);
    if (absl::IsResourceExhausted(response.status())) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      --k;  // the same submap again: a refusal stored nothing
    }
  }
  return stats;
}

OpStats RunQuerier(const LoadParams& params) {
  client::AtlasClient client = MakeClient(params);
  v1::QueryRegionRequest request;
  request.set_reference_submap_id(params.reference_id);
  v1::Box* box = request.mutable_box();
  box->mutable_min()->set_x(params.query_box.min.x());
  box->mutable_min()->set_y(params.query_box.min.y());
  box->mutable_min()->set_z(params.query_box.min.z());
  box->mutable_max()->set_x(params.query_box.max.x());
  box->mutable_max()->set_y(params.query_box.max.y());
  box->mutable_max()->set_z(params.query_box.max.z());
  OpStats stats;
  while (Clock::now() < params.stop) {
    std::ostringstream region;
    const Clock::time_point start = Clock::now();
    auto info = client.QueryRegion(request, region);
    if (info.ok()) {
      stats.latencies_ms.push_back(MillisecondsSince(start));
    } else {
      Count(info.status(), stats);
      if (absl::IsResourceExhausted(info.status())) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
  }
  return stats;
}

OpStats RunWatcher(const LoadParams& params) {
  client::AtlasClient client = MakeClient(params);
  OpStats stats;
  const double seconds = std::chrono::duration<double>(params.stop - Clock::now()).count();
  const absl::Status status = client.WatchJobs(0, seconds, [&](const v1::Job&) {
    ++stats.events;
    return Clock::now() < params.stop;
  });
  // Watching ends at the deadline by design; anything else is an error.
  if (!status.ok() && !absl::IsDeadlineExceeded(status)) Count(status, stats);
  return stats;
}

}  // namespace atlas::bench
