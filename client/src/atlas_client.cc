#include "atlas/client/atlas_client.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/byte_buffer.h>
#include <grpcpp/support/channel_arguments.h>
#include <grpcpp/support/client_interceptor.h>

#include <chrono>
#include <memory>
#include <utility>
#include <vector>

namespace atlas::client {
namespace {

// The two grpc.health.v1 messages are tiny; encoding them by hand avoids shipping a generated
// stub. HealthCheckRequest { string service = 1; }, HealthCheckResponse { ServingStatus status
// = 1; } (proto3 wire format: tag = field << 3 | wire type).
void AppendVarint(uint64_t value, std::string& out) {
  while (value >= 0x80) {
    out.push_back(static_cast<char>((value & 0x7f) | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

bool ReadVarint(const std::string& in, size_t& pos, uint64_t& value) {
  value = 0;
  for (int shift = 0; shift < 64 && pos < in.size(); shift += 7) {
    const auto byte = static_cast<uint8_t>(in[pos++]);
    value |= static_cast<uint64_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) return true;
  }
  return false;
}

std::string EncodeHealthCheckRequest(const std::string& service) {
  std::string out;
  if (!service.empty()) {
    out.push_back(static_cast<char>((1 << 3) | 2));  // field 1, length-delimited
    AppendVarint(service.size(), out);
    out += service;
  }
  return out;
}

absl::StatusOr<HealthState> DecodeHealthCheckResponse(const std::string& in) {
  uint64_t status = 0;  // absent field = UNKNOWN
  size_t pos = 0;
  while (pos < in.size()) {
    uint64_t tag = 0;
    if (!ReadVarint(in, pos, tag)) return absl::DataLossError("malformed health response");
    const uint64_t field = tag >> 3;
    const uint64_t wire_type = tag & 7;
    uint64_t value = 0;
    switch (wire_type) {
      case 0:
        if (!ReadVarint(in, pos, value)) return absl::DataLossError("malformed health response");
        if (field == 1) status = value;
        break;
      case 1:
        pos += 8;
        break;
      case 2:
        if (!ReadVarint(in, pos, value)) return absl::DataLossError("malformed health response");
        pos += value;
        break;
      case 5:
        pos += 4;
        break;
      default:
        return absl::DataLossError("malformed health response (wire type)");
    }
    if (pos > in.size()) return absl::DataLossError("truncated health response");
  }
  if (status > 3) return HealthState::kUnknown;
  return static_cast<HealthState>(status);
}

// Adds the bearer token to the initial metadata of every call on the channel, so that no RPC
// method can forget it.
class BearerTokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(std::string header) : header_(std::move(header)) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", header_);
    }
    methods->Proceed();
  }

 private:
  const std::string header_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(const std::string& token) : header_("Bearer " + token) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerTokenInterceptor(header_);
  }

 private:
  const std::string header_;
};

std::shared_ptr<grpc::ChannelCredentials> ChannelCredentials(const AtlasClientParams& params) {
  if (!params.tls && params.tls_ca_pem.empty() && params.tls_cert_pem.empty()) {
    return grpc::InsecureChannelCredentials();
  }
  grpc::SslCredentialsOptions options;
  options.pem_root_certs = params.tls_ca_pem;
  options.pem_cert_chain = params.tls_cert_pem;
  options.pem_private_key = params.tls_key_pem;
  return grpc::SslCredentials(options);
}

std::shared_ptr<grpc::Channel> MakeChannel(const AtlasClientParams& params) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(params.max_receive_message_bytes);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  if (!params.token.empty()) {
    interceptors.push_back(std::make_unique<BearerTokenFactory>(params.token));
  }
  return grpc::experimental::CreateCustomChannelWithInterceptors(
      params.target, ChannelCredentials(params), args, std::move(interceptors));
}

}  // namespace

const char* HealthStateName(HealthState state) {
  switch (state) {
    case HealthState::kServing:
      return "SERVING";
    case HealthState::kNotServing:
      return "NOT_SERVING";
    case HealthState::kServiceUnknown:
      return "SERVICE_UNKNOWN";
    case HealthState::kUnknown:
      break;
  }
  return "UNKNOWN";
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  // grpc::StatusCode and absl::StatusCode share the canonical numbering.
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

AtlasClient::AtlasClient(AtlasClientParams params) : AtlasClient(MakeChannel(params), params) {}

AtlasClient::AtlasClient(std::shared_ptr<grpc::Channel> channel, AtlasClientParams params)
    : params_(std::move(params)),
      channel_(std::move(channel)),
      stub_(v1::AtlasService::NewStub(channel_)) {}

void AtlasClient::SetDeadline(grpc::ClientContext& context, double seconds) const {
  if (seconds <= 0.0) return;
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000.0)));
}

absl::StatusOr<v1::UploadSubmapResponse> AtlasClient::UploadSubmap(const v1::UploadHeader& header,
                                                                   std::istream& octree) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  v1::UploadSubmapResponse response;
  auto writer = stub_->UploadSubmap(&context, &response);
  v1::UploadSubmapRequest request;
  *request.mutable_header() = header;
  bool stream_ok = writer->Write(request);
  std::string buffer(params_.chunk_bytes, '\0');
  bool read_failed = false;
  while (stream_ok) {
    octree.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = octree.gcount();
    if (got > 0) {
      request.set_chunk(buffer.data(), static_cast<size_t>(got));
      stream_ok = writer->Write(request);
    }
    if (!octree) {
      read_failed = octree.bad();
      break;
    }
  }
  if (read_failed) {
    context.TryCancel();
    writer->Finish().ok();  // the cancellation status is not the interesting one
    return absl::DataLossError("reading the octree to upload failed");
  }
  // A failed Write means the server ended the call early; Finish() then carries its reason.
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

template <typename Request, typename Response>
absl::StatusOr<Response> AtlasClient::Unary(
    grpc::Status (v1::AtlasService::Stub::*method)(grpc::ClientContext*, const Request&, Response*),
    const Request& request) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  Response response;
  const grpc::Status status = (stub_.get()->*method)(&context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

absl::StatusOr<v1::DeleteSubmapResponse> AtlasClient::DeleteSubmap(const std::string& submap_id) {
  v1::DeleteSubmapRequest request;
  request.set_submap_id(submap_id);
  return Unary(&v1::AtlasService::Stub::DeleteSubmap, request);
}

absl::StatusOr<std::vector<v1::SubmapInfo>> AtlasClient::ListSubmaps(const std::string& robot_id) {
  v1::ListSubmapsRequest request;
  request.set_robot_id(robot_id);
  auto response = Unary(&v1::AtlasService::Stub::ListSubmaps, request);
  if (!response.ok()) return response.status();
  return std::vector<v1::SubmapInfo>(response->submaps().begin(), response->submaps().end());
}

namespace {

// Reads a `info first, then chunks` stream into `out`. Response is GetSubmapResponse,
// QueryRegionResponse or BackupChunk, which share that shape. `bytes_written`, when given,
// receives how many bytes went to `out`.
template <typename Response, typename Info>
absl::StatusOr<Info> ReadChunkedStream(grpc::ClientContext& context,
                                       grpc::ClientReader<Response>& reader, std::ostream& out,
                                       const Info& (Response::*info_of)() const,
                                       bool (Response::*has_info)() const,
                                       uint64_t* bytes_written = nullptr) {
  Response message;
  Info info;
  bool have_info = false;
  bool write_failed = false;
  while (reader.Read(&message)) {
    if ((message.*has_info)()) {
      info = (message.*info_of)();
      have_info = true;
    } else if (!message.chunk().empty()) {
      out.write(message.chunk().data(), static_cast<std::streamsize>(message.chunk().size()));
      if (!out) {
        write_failed = true;
        context.TryCancel();
        break;
      }
      if (bytes_written != nullptr) *bytes_written += message.chunk().size();
    }
  }
  const grpc::Status status = reader.Finish();
  if (write_failed) return absl::DataLossError("writing the received bytes failed");
  if (!status.ok()) return FromGrpcStatus(status);
  if (!have_info) return absl::DataLossError("the server's stream carried no info message");
  return info;
}

}  // namespace

absl::StatusOr<v1::SubmapInfo> AtlasClient::GetSubmap(const std::string& submap_id,
                                                      uint32_t version, std::ostream& out) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  v1::GetSubmapRequest request;
  request.set_submap_id(submap_id);
  request.set_version(version);
  auto reader = stub_->GetSubmap(&context, request);
  return ReadChunkedStream<v1::GetSubmapResponse, v1::SubmapInfo>(
      context, *reader, out, &v1::GetSubmapResponse::info, &v1::GetSubmapResponse::has_info);
}

absl::StatusOr<v1::RegionInfo> AtlasClient::QueryRegion(const v1::QueryRegionRequest& request,
                                                        std::ostream& out) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  auto reader = stub_->QueryRegion(&context, request);
  return ReadChunkedStream<v1::QueryRegionResponse, v1::RegionInfo>(
      context, *reader, out, &v1::QueryRegionResponse::info, &v1::QueryRegionResponse::has_info);
}

absl::StatusOr<GridMap> AtlasClient::QueryGrid2D(const v1::QueryGrid2DRequest& request) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  auto reader = stub_->QueryGrid2D(&context, request);
  v1::QueryGrid2DResponse message;
  GridMap map;
  bool have_info = false;
  absl::Status received;
  while (received.ok() && reader->Read(&message)) {
    if (message.has_info()) {
      map.info = message.info();
      have_info = true;
    } else if (!have_info) {
      received = absl::DataLossError("the server's grid rows came before its info message");
    } else {
      received = AppendGridRows(message.rows(), map);
    }
  }
  if (!received.ok()) context.TryCancel();
  const grpc::Status status = reader->Finish();
  if (!received.ok()) return received;
  if (!status.ok()) return FromGrpcStatus(status);
  if (!have_info) return absl::DataLossError("the server's stream carried no info message");
  if (absl::Status complete =
          CheckGridComplete(map, request.with_heights(), request.with_sources());
      !complete.ok()) {
    return complete;
  }
  return map;
}

absl::StatusOr<v1::BackupInfo> AtlasClient::Backup(std::ostream& out) {
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  auto reader = stub_->Backup(&context, v1::BackupRequest());
  uint64_t received = 0;
  auto info = ReadChunkedStream<v1::BackupChunk, v1::BackupInfo>(
      context, *reader, out, &v1::BackupChunk::info, &v1::BackupChunk::has_info, &received);
  if (!info.ok()) return info.status();
  if (received != info->byte_size()) {
    return absl::DataLossError(
        absl::StrCat("the backup stream ended after ", received, " bytes of ", info->byte_size()));
  }
  return info;
}

absl::StatusOr<v1::GetGraphResponse> AtlasClient::GetGraph() {
  return Unary(&v1::AtlasService::Stub::GetGraph, v1::GetGraphRequest());
}

absl::StatusOr<v1::Job> AtlasClient::GetJob(uint64_t job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  return Unary(&v1::AtlasService::Stub::GetJob, request);
}

absl::StatusOr<std::vector<v1::Job>> AtlasClient::ListJobs(bool active_only) {
  v1::ListJobsRequest request;
  request.set_active_only(active_only);
  auto response = Unary(&v1::AtlasService::Stub::ListJobs, request);
  if (!response.ok()) return response.status();
  return std::vector<v1::Job>(response->jobs().begin(), response->jobs().end());
}

absl::Status AtlasClient::WatchJobs(uint64_t job_id, double timeout_seconds,
                                    const std::function<bool(const v1::Job&)>& on_job) {
  grpc::ClientContext context;
  SetDeadline(context, timeout_seconds);
  v1::WatchJobsRequest request;
  request.set_job_id(job_id);
  auto reader = stub_->WatchJobs(&context, request);
  v1::Job job;
  bool stopped = false;
  while (reader->Read(&job)) {
    if (!on_job(job)) {
      stopped = true;
      context.TryCancel();
      break;
    }
  }
  const grpc::Status status = reader->Finish();
  if (stopped) return absl::OkStatus();
  return FromGrpcStatus(status);
}

absl::StatusOr<v1::GetStatusResponse> AtlasClient::GetStatus() {
  return Unary(&v1::AtlasService::Stub::GetStatus, v1::GetStatusRequest());
}

absl::StatusOr<std::vector<v1::GraphEdge>> AtlasClient::ListEdges(const std::string& submap_id) {
  v1::ListEdgesRequest request;
  request.set_submap_id(submap_id);
  auto response = Unary(&v1::AtlasService::Stub::ListEdges, request);
  if (!response.ok()) return response.status();
  return std::vector<v1::GraphEdge>(response->edges().begin(), response->edges().end());
}

absl::StatusOr<v1::GraphEdge> AtlasClient::RejectEdge(int64_t edge_id) {
  v1::EdgeIdRequest request;
  request.set_edge_id(edge_id);
  return Unary(&v1::AtlasService::Stub::RejectEdge, request);
}

absl::StatusOr<v1::GraphEdge> AtlasClient::PinEdge(int64_t edge_id) {
  v1::EdgeIdRequest request;
  request.set_edge_id(edge_id);
  return Unary(&v1::AtlasService::Stub::PinEdge, request);
}

absl::StatusOr<v1::GraphEdge> AtlasClient::LinkSubmaps(const std::string& from_submap_id,
                                                       const std::string& to_submap_id,
                                                       const std::array<double, 16>& T_from_to) {
  v1::LinkSubmapsRequest request;
  request.set_from_submap_id(from_submap_id);
  request.set_to_submap_id(to_submap_id);
  for (const double value : T_from_to) request.mutable_t_from_to()->add_m(value);
  return Unary(&v1::AtlasService::Stub::LinkSubmaps, request);
}

absl::StatusOr<v1::Job> AtlasClient::Realign(const std::string& submap_id) {
  v1::SubmapIdRequest request;
  request.set_submap_id(submap_id);
  return Unary(&v1::AtlasService::Stub::Realign, request);
}

absl::StatusOr<v1::Component> AtlasClient::SetAnchor(const std::string& submap_id) {
  v1::SubmapIdRequest request;
  request.set_submap_id(submap_id);
  return Unary(&v1::AtlasService::Stub::SetAnchor, request);
}

absl::StatusOr<HealthState> AtlasClient::CheckHealth(const std::string& service) {
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  SetDeadline(context, params_.rpc_timeout_seconds);
  grpc::CompletionQueue queue;
  const std::string encoded = EncodeHealthCheckRequest(service);
  grpc::Slice slice(encoded);
  grpc::ByteBuffer request(&slice, 1);
  auto call = generic.PrepareUnaryCall(&context, "/grpc.health.v1.Health/Check", request, &queue);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  call->Finish(&response, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  const bool got = queue.Next(&tag, &ok);
  queue.Shutdown();
  while (queue.Next(&tag, &ok)) {
  }
  if (!got) return absl::InternalError("health check: completion queue shut down");
  if (!status.ok()) return FromGrpcStatus(status);
  std::vector<grpc::Slice> slices;
  if (!response.Dump(&slices).ok()) return absl::DataLossError("health check: unreadable response");
  std::string bytes;
  for (const grpc::Slice& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return DecodeHealthCheckResponse(bytes);
}

}  // namespace atlas::client
