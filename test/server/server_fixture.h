// In-process AtlasServer on 127.0.0.1:0 with a fresh temporary database, and a typed stub.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "atlas/server/atlas_server.h"
#include "atlas/v1/atlas.grpc.pb.h"

namespace atlas::server::testing {

inline std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

inline std::string MakeTempDir() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "atlas_server_test_XXXXXX").string();
  char* made = mkdtemp(pattern.data());
  return made != nullptr ? std::string(made) : std::string();
}

inline v1::Matrix4 MatrixProto(const Eigen::Matrix4d& m) {
  v1::Matrix4 out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.add_m(m(r, c));
  }
  return out;
}

inline v1::UploadHeader Header(const std::string& robot, const std::string& submap,
                               v1::OctreeFormat format = v1::OCTREE_FORMAT_BT) {
  v1::UploadHeader header;
  header.set_robot_id(robot);
  header.set_submap_id(submap);
  header.set_format(format);
  header.mutable_pose()->mutable_unknown();
  return header;
}

// A header whose pose is T_reference_submap relative to a stored submap.
inline v1::UploadHeader RelativeHeader(const std::string& robot, const std::string& submap,
                                       const std::string& reference,
                                       const Eigen::Matrix4d& T_reference_submap) {
  v1::UploadHeader header = Header(robot, submap);
  header.mutable_pose()->mutable_relative()->set_reference_submap_id(reference);
  *header.mutable_pose()->mutable_relative()->mutable_t_reference_submap() =
      MatrixProto(T_reference_submap);
  return header;
}

inline grpc::Status Upload(v1::AtlasService::Stub& stub, const v1::UploadHeader& header,
                           const std::string& bytes, v1::UploadSubmapResponse* response,
                           size_t chunk = 1u << 20) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto writer = stub.UploadSubmap(&context, response);
  v1::UploadSubmapRequest message;
  *message.mutable_header() = header;
  bool open = writer->Write(message);
  for (size_t offset = 0; open && offset < bytes.size(); offset += chunk) {
    message.Clear();
    message.set_chunk(bytes.substr(offset, chunk));
    open = writer->Write(message);
  }
  writer->WritesDone();
  return writer->Finish();
}

struct Fetched {
  grpc::Status status;
  std::string bytes;
};

// Drains a stream whose first message carries `Info` and the rest chunks of bytes.
template <typename Message, typename Info>
Fetched DrainChunks(grpc::ClientReader<Message>& reader, Info* info) {
  Message message;
  Fetched fetched;
  while (reader.Read(&message)) {
    if (message.has_info()) {
      if (info != nullptr) *info = message.info();
    } else {
      fetched.bytes += message.chunk();
    }
  }
  fetched.status = reader.Finish();
  return fetched;
}

inline Fetched FetchRegion(v1::AtlasService::Stub& stub, const v1::QueryRegionRequest& request,
                           v1::RegionInfo* info) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  auto reader = stub.QueryRegion(&context, request);
  return DrainChunks(*reader, info);
}

inline Fetched FetchSubmap(v1::AtlasService::Stub& stub, const std::string& id,
                           v1::SubmapInfo* info) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::GetSubmapRequest request;
  request.set_submap_id(id);
  auto reader = stub.GetSubmap(&context, request);
  return DrainChunks(*reader, info);
}

// Polls until the job is done or failed; bounded by `timeout`. Jobs refine or align against stored
// submaps: on a loaded 2-core machine that takes minutes.
inline v1::Job WaitForJob(v1::AtlasService::Stub& stub, uint64_t job_id,
                          std::chrono::seconds timeout = std::chrono::seconds(600)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  v1::Job job;
  while (std::chrono::steady_clock::now() < deadline) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_job_id(job_id);
    job.Clear();
    if (stub.GetJob(&context, request, &job).ok() &&
        (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED)) {
      return job;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return job;
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    ASSERT_FALSE(dir_.empty());
    config_.listen = "127.0.0.1:0";
    config_.db = dir_ + "/atlas.db";
    config_.workers = 2;
    config_.cores = 2;  // the thread budget holds on a machine with fewer cores too
    config_.shutdown_grace_seconds = 5;
  }
  void TearDown() override {
    stub_.reset();
    server_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  void StartServer() {
    auto server = AtlasServer::Start(config_, nullptr);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    stub_ = v1::AtlasService::NewStub(channel_);
  }
  v1::GetGraphResponse Graph() {
    grpc::ClientContext context;
    v1::GetGraphResponse graph;
    EXPECT_TRUE(stub_->GetGraph(&context, v1::GetGraphRequest(), &graph).ok());
    return graph;
  }
  std::vector<v1::SubmapInfo> List() {
    grpc::ClientContext context;
    v1::ListSubmapsResponse response;
    EXPECT_TRUE(stub_->ListSubmaps(&context, v1::ListSubmapsRequest(), &response).ok());
    return {response.submaps().begin(), response.submaps().end()};
  }

  std::string dir_;
  ServerConfig config_;
  std::unique_ptr<AtlasServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::AtlasService::Stub> stub_;
};

}  // namespace atlas::server::testing
