#include "atlas_session.h"

#include <grpcpp/create_channel.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/server/conversions.h"

namespace atlas::integration {
namespace {

bool Ended(const v1::Job& job) {
  return job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED;
}

client::AtlasClientParams ClientParams(const std::string& address) {
  client::AtlasClientParams params;
  params.target = address;
  return params;
}

}  // namespace

v1::PoseHint UnknownPoseHint() {
  v1::PoseHint hint;
  hint.mutable_unknown();
  return hint;
}

v1::PoseHint RelativePoseHint(const std::string& reference_id,
                              const alignment::Transform& T_reference_submap) {
  v1::PoseHint hint;
  hint.mutable_relative()->set_reference_submap_id(reference_id);
  *hint.mutable_relative()->mutable_t_reference_submap() =
      server::MatrixToProto(T_reference_submap.matrix());
  return hint;
}

v1::PoseHint OdometryPoseHint(const alignment::Transform& T_odom_submap) {
  v1::PoseHint hint;
  *hint.mutable_odometry()->mutable_t_odom_submap() = server::MatrixToProto(T_odom_submap.matrix());
  return hint;
}

JobLog::JobLog(std::shared_ptr<grpc::Channel> channel)
    : stub_(v1::AtlasService::NewStub(std::move(channel))), thread_([this] { Run(); }) {}

JobLog::~JobLog() {
  context_.TryCancel();
  thread_.join();
}

void JobLog::Run() {
  auto reader = stub_->WatchJobs(&context_, v1::WatchJobsRequest());
  v1::Job job;
  while (reader->Read(&job)) {
    std::lock_guard<std::mutex> lock(mutex_);
    Seen& seen = jobs_[job.job_id()];
    seen.last = job;
    if (!job.stage().empty() &&
        std::find(seen.stages.begin(), seen.stages.end(), job.stage()) == seen.stages.end()) {
      seen.stages.push_back(job.stage());
    }
    if (Ended(job) && !seen.ended_at) seen.ended_at = std::chrono::steady_clock::now();
    changed_.notify_all();
  }
  reader->Finish();
  std::lock_guard<std::mutex> lock(mutex_);
  stream_ended_ = true;
  changed_.notify_all();
}

absl::StatusOr<std::vector<v1::Job>> JobLog::WaitForEnd(const std::vector<uint64_t>& job_ids,
                                                        std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock<std::mutex> lock(mutex_);
  std::vector<v1::Job> ended;
  for (uint64_t id : job_ids) {
    const bool done = changed_.wait_until(lock, deadline, [&] {
      auto it = jobs_.find(id);
      return stream_ended_ || (it != jobs_.end() && Ended(it->second.last));
    });
    auto it = jobs_.find(id);
    if (!done || it == jobs_.end() || !Ended(it->second.last)) {
      const std::string state =
          it == jobs_.end() ? "never seen" : v1::JobState_Name(it->second.last.state());
      return absl::DeadlineExceededError(
          absl::StrCat("job ", id, " did not end within ", timeout.count(), " ms (", state,
                       stream_ended_ ? ", the job stream ended)" : ")"));
    }
    ended.push_back(it->second.last);
  }
  return ended;
}

std::vector<std::string> JobLog::Stages(uint64_t job_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = jobs_.find(job_id);
  return it == jobs_.end() ? std::vector<std::string>() : it->second.stages;
}

std::optional<SteadyTime> JobLog::EndedAt(uint64_t job_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = jobs_.find(job_id);
  return it == jobs_.end() ? std::nullopt : it->second.ended_at;
}

AtlasSession::AtlasSession(const std::string& address)
    : channel_(grpc::CreateChannel(address, grpc::InsecureChannelCredentials())),
      client_(channel_, ClientParams(address)),
      jobs_(std::make_unique<JobLog>(channel_)) {}

absl::StatusOr<uint64_t> AtlasSession::Upload(const std::string& robot_id,
                                              const bench::SubmapCut& cut,
                                              const v1::PoseHint& hint) {
  const std::string bytes = cut.EncodeBinary();
  v1::UploadHeader header;
  header.set_robot_id(robot_id);
  header.set_submap_id(cut.id);
  header.set_format(v1::OCTREE_FORMAT_BT);
  header.set_total_bytes(bytes.size());
  *header.mutable_pose() = hint;
  std::istringstream in(bytes);
  auto response = client_.UploadSubmap(header, in);
  if (!response.ok()) return response.status();
  return response->job_id();
}

absl::StatusOr<v1::GetGraphResponse> AtlasSession::Graph() { return client_.GetGraph(); }

namespace {

bool AllPosesOptimised(const v1::GetGraphResponse& graph) {
  return std::all_of(graph.components().begin(), graph.components().end(),
                     [](const v1::Component& c) { return c.poses_optimised(); });
}

}  // namespace

absl::StatusOr<v1::GetGraphResponse> AtlasSession::OptimisedGraph() {
  // The optimisation runs on the worker pool after each change: bounded wait, then the answer.
  constexpr int kPolls = 600;
  constexpr auto kPollEvery = std::chrono::milliseconds(100);
  for (int poll = 0;; ++poll) {
    auto graph = client_.GetGraph();
    if (!graph.ok() || AllPosesOptimised(*graph)) return graph;
    if (poll == kPolls) return absl::DeadlineExceededError("poses not optimised after 60 s");
    std::this_thread::sleep_for(kPollEvery);
  }
}

absl::StatusOr<std::map<std::string, PlacedSubmap>> AtlasSession::Placements() {
  auto graph = OptimisedGraph();
  if (!graph.ok()) return graph.status();
  std::map<std::string, PlacedSubmap> placed;
  for (const v1::GraphNode& node : graph->nodes()) {
    auto pose = server::RigidMatrixFromProto(node.pose(), "pose of " + node.submap_id());
    if (!pose.ok()) return pose.status();
    placed[node.submap_id()] =
        PlacedSubmap{node.component_id(), server::TransformFromMatrix(*pose)};
  }
  return placed;
}

absl::StatusOr<RegionOctree> AtlasSession::QueryRegion(const alignment::Box& box_reference,
                                                       const std::string& reference_id) {
  v1::QueryRegionRequest request;
  *request.mutable_box() = server::BoxToProto(server::AxisBoxFromBox(box_reference));
  request.set_reference_submap_id(reference_id);
  std::ostringstream bytes;
  auto info = client_.QueryRegion(request, bytes);
  if (!info.ok()) return info.status();
  auto tree = alignment::DecodeOctree(bytes.str(), alignment::OctreeFormat::kBinary);
  if (!tree.ok()) return tree.status();
  return RegionOctree{*info, std::move(*tree)};
}

}  // namespace atlas::integration
