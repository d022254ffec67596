// The atlas.v1.AtlasService gRPC service: admits the caller (access_policy.h), converts
// messages (conversions.h), calls the coordinator, maps errors with ToGrpcStatus, and streams
// octrees in 1 MiB chunks. Handlers never block on the worker pool; nothing throws out of a
// handler. WatchJobs runs on gRPC's callback API (job_watch.h), so a watcher holds no server
// thread; the others are synchronous.
//
// Thread safety: thread-safe (gRPC calls the handlers from many threads).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "atlas/server/access_policy.h"
#include "atlas/server/coordinator.h"
#include "atlas/server/job_watch.h"
#include "atlas/v1/atlas.grpc.pb.h"

namespace spdlog {
class logger;
}

namespace atlas::server {

inline constexpr size_t kChunkBytes = 1u << 20;

class AtlasServiceImpl final
    : public v1::AtlasService::WithCallbackMethod_WatchJobs<v1::AtlasService::Service> {
 public:
  struct Params {
    int max_concurrent_uploads = 64;  // upload streams open at once; more: RESOURCE_EXHAUSTED
    int max_watchers = 256;           // WatchJobs streams open at once; more: RESOURCE_EXHAUSTED
  };
  // `access` decides who may call what; it must outlive the service.
  AtlasServiceImpl(Coordinator& coordinator, const AccessPolicy& access,
                   std::shared_ptr<spdlog::logger> logger, int64_t started_unix_ms,
                   const Params& params);

  grpc::Status UploadSubmap(grpc::ServerContext* context,
                            grpc::ServerReader<v1::UploadSubmapRequest>* reader,
                            v1::UploadSubmapResponse* response) override;
  grpc::Status DeleteSubmap(grpc::ServerContext* context, const v1::DeleteSubmapRequest* request,
                            v1::DeleteSubmapResponse* response) override;
  grpc::Status ListSubmaps(grpc::ServerContext* context, const v1::ListSubmapsRequest* request,
                           v1::ListSubmapsResponse* response) override;
  grpc::Status GetSubmap(grpc::ServerContext* context, const v1::GetSubmapRequest* request,
                         grpc::ServerWriter<v1::GetSubmapResponse>* writer) override;
  grpc::Status QueryRegion(grpc::ServerContext* context, const v1::QueryRegionRequest* request,
                           grpc::ServerWriter<v1::QueryRegionResponse>* writer) override;
  grpc::Status QueryGrid2D(grpc::ServerContext* context, const v1::QueryGrid2DRequest* request,
                           grpc::ServerWriter<v1::QueryGrid2DResponse>* writer) override;
  grpc::Status GetGraph(grpc::ServerContext* context, const v1::GetGraphRequest* request,
                        v1::GetGraphResponse* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::ServerWriteReactor<v1::Job>* WatchJobs(grpc::CallbackServerContext* context,
                                               const v1::WatchJobsRequest* request) override;
  grpc::Status GetStatus(grpc::ServerContext* context, const v1::GetStatusRequest* request,
                         v1::GetStatusResponse* response) override;
  grpc::Status ListEdges(grpc::ServerContext* context, const v1::ListEdgesRequest* request,
                         v1::ListEdgesResponse* response) override;
  grpc::Status RejectEdge(grpc::ServerContext* context, const v1::EdgeIdRequest* request,
                          v1::GraphEdge* response) override;
  grpc::Status PinEdge(grpc::ServerContext* context, const v1::EdgeIdRequest* request,
                       v1::GraphEdge* response) override;
  grpc::Status LinkSubmaps(grpc::ServerContext* context, const v1::LinkSubmapsRequest* request,
                           v1::GraphEdge* response) override;
  grpc::Status Realign(grpc::ServerContext* context, const v1::SubmapIdRequest* request,
                       v1::Job* response) override;
  grpc::Status SetAnchor(grpc::ServerContext* context, const v1::SubmapIdRequest* request,
                         v1::Component* response) override;
  grpc::Status Backup(grpc::ServerContext* context, const v1::BackupRequest* request,
                      grpc::ServerWriter<v1::BackupChunk>* writer) override;

 private:
  // Every handler starts here: the caller behind the call's token, if `method`'s rule admits
  // it. Refusals are logged.
  absl::StatusOr<Caller> Admit(const grpc::ServerContextBase& context,
                               std::string_view method) const;

  Coordinator& coordinator_;
  const AccessPolicy& access_;
  std::shared_ptr<spdlog::logger> logger_;
  const int64_t started_unix_ms_;
  StreamSlots uploads_;
  StreamSlots watchers_;
};

}  // namespace atlas::server
