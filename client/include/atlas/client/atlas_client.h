// A typed client over the atlas.v1 gRPC stub: one method per RPC, absl::Status instead of
// grpc::Status, and the chunked streams (upload, download, region) hidden behind std::istream /
// std::ostream so that callers never see the chunk protocol.
//
// Thread safety: thread-compatible. One AtlasClient may be used by one thread at a time; the
// underlying channel is thread-safe, so separate AtlasClient objects over one channel may run
// concurrently.
#pragma once

#include <grpcpp/channel.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/client/grid_map.h"
#include "atlas/v1/atlas.grpc.pb.h"

namespace atlas::client {

struct AtlasClientParams {
  std::string target = "127.0.0.1:50051";     // HOST:PORT of atlasd
  double rpc_timeout_seconds = 600.0;         // deadline of each unary or streaming call, seconds
  size_t chunk_bytes = size_t{1} << 20;       // upload chunk size, bytes (1 MiB)
  int max_receive_message_bytes = 256 << 20;  // for large graphs, bytes
  std::string token;         // bearer token sent with every call; empty = none (auth off)
  bool tls = false;          // TLS; implied by tls_ca_pem or tls_cert_pem
  std::string tls_ca_pem;    // CA certificates (PEM) that atlasd's certificate must chain to;
                             // empty = the system's CAs
  std::string tls_cert_pem;  // client certificate (PEM), for servers that require one (mTLS)
  std::string tls_key_pem;   // the client certificate's private key (PEM)
};

// Standard grpc.health.v1 serving states (HealthCheckResponse.ServingStatus).
enum class HealthState { kUnknown = 0, kServing = 1, kNotServing = 2, kServiceUnknown = 3 };
const char* HealthStateName(HealthState state);

// Maps a grpc::Status onto the absl::Status with the same code and message.
absl::Status FromGrpcStatus(const grpc::Status& status);

class AtlasClient {
 public:
  // Creates a channel to params.target: TLS when asked for, plain otherwise (loopback); the
  // token, if any, goes with every call as "authorization: Bearer <token>".
  explicit AtlasClient(AtlasClientParams params);
  // Uses an existing channel (tests, shared channels).
  AtlasClient(std::shared_ptr<grpc::Channel> channel, AtlasClientParams params);

  // Sends `header`, then the bytes of `octree` in params.chunk_bytes chunks. total_bytes in the
  // header is sent as given (0 = not announced).
  absl::StatusOr<v1::UploadSubmapResponse> UploadSubmap(const v1::UploadHeader& header,
                                                        std::istream& octree);

  absl::StatusOr<v1::DeleteSubmapResponse> DeleteSubmap(const std::string& submap_id);
  absl::StatusOr<std::vector<v1::SubmapInfo>> ListSubmaps(const std::string& robot_id);

  // Writes the stored bytes to `out` as they arrive; returns the info message.
  absl::StatusOr<v1::SubmapInfo> GetSubmap(const std::string& submap_id, uint32_t version,
                                           std::ostream& out);

  // Writes the merged octree's bytes to `out` as they arrive; returns the info message.
  absl::StatusOr<v1::RegionInfo> QueryRegion(const v1::QueryRegionRequest& request,
                                             std::ostream& out);

  // The region's 2D grid with the layers the request asks for, checked row by row; DATA_LOSS
  // when the stream is out of order or incomplete.
  absl::StatusOr<GridMap> QueryGrid2D(const v1::QueryGrid2DRequest& request);

  absl::StatusOr<v1::GetGraphResponse> GetGraph();
  absl::StatusOr<v1::Job> GetJob(uint64_t job_id);
  absl::StatusOr<std::vector<v1::Job>> ListJobs(bool active_only);

  // Calls on_job for the current state of the matching jobs, then for every change, until
  // on_job returns false (OK), the deadline passes (DEADLINE_EXCEEDED) or the server ends the
  // stream. job_id 0 = every job.
  absl::Status WatchJobs(uint64_t job_id, double timeout_seconds,
                         const std::function<bool(const v1::Job&)>& on_job);

  absl::StatusOr<v1::GetStatusResponse> GetStatus();

  // Admin control of the graph. submap_id "" = every edge.
  absl::StatusOr<std::vector<v1::GraphEdge>> ListEdges(const std::string& submap_id);
  absl::StatusOr<v1::GraphEdge> RejectEdge(int64_t edge_id);
  absl::StatusOr<v1::GraphEdge> PinEdge(int64_t edge_id);
  // A manual edge T_from_to (to's coordinates -> from's frame), row-major.
  absl::StatusOr<v1::GraphEdge> LinkSubmaps(const std::string& from_submap_id,
                                            const std::string& to_submap_id,
                                            const std::array<double, 16>& T_from_to);
  // The queued realign job.
  absl::StatusOr<v1::Job> Realign(const std::string& submap_id);
  // The submap's component after the change.
  absl::StatusOr<v1::Component> SetAnchor(const std::string& submap_id);

  // Writes an online copy of the whole database to `out` as it arrives (admin); returns its
  // info. DATA_LOSS when fewer bytes arrive than the info announced.
  absl::StatusOr<v1::BackupInfo> Backup(std::ostream& out);

  // grpc.health.v1.Health/Check for `service` ("" = the whole server). Called through the
  // generic stub with a hand-encoded request, because Debian's gRPC ships no health stub.
  absl::StatusOr<HealthState> CheckHealth(const std::string& service = "");

  const AtlasClientParams& params() const { return params_; }

 private:
  void SetDeadline(grpc::ClientContext& context, double seconds) const;
  // One unary call with the RPC deadline.
  template <typename Request, typename Response>
  absl::StatusOr<Response> Unary(grpc::Status (v1::AtlasService::Stub::*method)(
                                     grpc::ClientContext*, const Request&, Response*),
                                 const Request& request);

  AtlasClientParams params_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::AtlasService::Stub> stub_;
};

}  // namespace atlas::client
