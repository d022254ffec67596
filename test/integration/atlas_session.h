// A robot's and an operator's side of a running atlasd, for the end-to-end tests and the
// end-to-end benchmark: upload a cut submap with a pose hint, wait (bounded) for its job while
// recording every stage the job went through, read the submaps' poses from the graph and query
// a region as an octree. Everything goes over gRPC through the real client library.
//
// Thread safety: JobLog is thread-safe. AtlasSession is thread-compatible (one thread at a time);
// sessions over the same address may run on different threads at once.
#pragma once

#include <octomap/OcTree.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"
#include "atlas/client/atlas_client.h"
#include "atlas/v1/atlas.grpc.pb.h"
#include "submap_cuts.h"

namespace atlas::integration {

v1::PoseHint UnknownPoseHint();
v1::PoseHint RelativePoseHint(const std::string& reference_id,
                              const alignment::Transform& T_reference_submap);
v1::PoseHint OdometryPoseHint(const alignment::Transform& T_odom_submap);

using SteadyTime = std::chrono::steady_clock::time_point;

// Every change of every job as WatchJobs streams it, from the moment of construction, on a
// thread of its own (the server numbers changes, so none is missed between two reads).
class JobLog {
 public:
  explicit JobLog(std::shared_ptr<grpc::Channel> channel);
  ~JobLog();  // cancels the stream and joins the thread
  JobLog(const JobLog&) = delete;
  JobLog& operator=(const JobLog&) = delete;

  // Waits up to `timeout` until each job is done or failed; their last states, in the order
  // asked. DEADLINE_EXCEEDED names the first job still open.
  absl::StatusOr<std::vector<v1::Job>> WaitForEnd(const std::vector<uint64_t>& job_ids,
                                                  std::chrono::milliseconds timeout);
  // The stages the job went through, in order, each once.
  std::vector<std::string> Stages(uint64_t job_id) const;
  // When this process first saw the job done or failed.
  std::optional<SteadyTime> EndedAt(uint64_t job_id) const;

 private:
  struct Seen {
    v1::Job last;
    std::vector<std::string> stages;
    std::optional<SteadyTime> ended_at;
  };
  void Run();

  std::unique_ptr<v1::AtlasService::Stub> stub_;
  grpc::ClientContext context_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<uint64_t, Seen> jobs_;
  bool stream_ended_ = false;
  std::thread thread_;
};

// A node of the graph: its component and T_component_submap.
struct PlacedSubmap {
  std::string component_id;
  alignment::Transform T_component_submap = alignment::Transform::Identity();
};

struct RegionOctree {
  v1::RegionInfo info;
  std::unique_ptr<octomap::OcTree> tree;  // in the reference submap's frame
};

class AtlasSession {
 public:
  explicit AtlasSession(const std::string& address);

  // Uploads the cut's .bt bytes; returns the job id.
  absl::StatusOr<uint64_t> Upload(const std::string& robot_id, const bench::SubmapCut& cut,
                                  const v1::PoseHint& hint);
  absl::StatusOr<v1::GetGraphResponse> Graph();
  // The graph once every component's poses come from the optimised pose set (polled for at
  // most a minute; DEADLINE_EXCEEDED after that).
  absl::StatusOr<v1::GetGraphResponse> OptimisedGraph();
  // Every node of OptimisedGraph() by submap id.
  absl::StatusOr<std::map<std::string, PlacedSubmap>> Placements();
  // The merged region over `box_reference` (frame of `reference_id`; empty = the largest
  // component's anchor).
  absl::StatusOr<RegionOctree> QueryRegion(const alignment::Box& box_reference,
                                           const std::string& reference_id);

  client::AtlasClient& client() { return client_; }
  JobLog& jobs() { return *jobs_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  client::AtlasClient client_;
  std::unique_ptr<JobLog> jobs_;
};

}  // namespace atlas::integration
