#include "atlas/server/atlas_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "atlas/common/printable.h"
#include "atlas/server/conversions.h"
#include "atlas/server/dot_writer.h"
#include "atlas/server/error_mapping.h"
#include "atlas/server/grid_conversions.h"
#include "atlas/server/id_check.h"
#include "atlas/server/node_status.h"

namespace atlas::server {
namespace {

grpc::Status Invalid(const std::string& message) {
  return ToGrpcStatus(absl::InvalidArgumentError(message));
}

// Stops the work of a call whose client has gone or whose deadline has passed. Safe to ask
// from any thread while the call runs.
alignment::StopCheck CallStop(const grpc::ServerContext& context) {
  return [&context]() -> absl::Status {
    if (context.deadline() <= std::chrono::system_clock::now()) {
      return absl::DeadlineExceededError("the call's deadline passed");
    }
    if (context.IsCancelled()) return absl::CancelledError("the client cancelled the call");
    return absl::OkStatus();
  };
}

grpc::Status ClientGone() { return ToGrpcStatus(absl::CancelledError("client gone")); }

// Streams `bytes` after the info message in kChunkBytes chunks (Response has a `chunk` part).
template <typename Response>
grpc::Status WriteChunks(const std::string& bytes, const grpc::ServerContext& context,
                         grpc::ServerWriter<Response>* writer) {
  Response message;
  for (size_t offset = 0; offset < bytes.size(); offset += kChunkBytes) {
    if (context.IsCancelled()) return ToGrpcStatus(absl::CancelledError("cancelled"));
    message.set_chunk(bytes.substr(offset, kChunkBytes));
    if (!writer->Write(message)) return ClientGone();
  }
  return grpc::Status::OK;
}

int64_t MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                               start)
      .count();
}

// Streams the file at `path` in kChunkBytes chunks, asking `stop` before each one.
grpc::Status StreamFileChunks(const std::string& path, const alignment::StopCheck& stop,
                              grpc::ServerWriter<v1::BackupChunk>* writer) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return ToGrpcStatus(absl::InternalError(absl::StrCat("cannot read '", path, "'")));
  std::string buffer(kChunkBytes, '\0');
  v1::BackupChunk message;
  while (in) {
    if (auto status = stop(); !status.ok()) return ToGrpcStatus(status);
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = static_cast<size_t>(in.gcount());
    if (got == 0) break;
    message.set_chunk(buffer.data(), got);
    if (!writer->Write(message)) return ClientGone();
  }
  if (in.bad())
    return ToGrpcStatus(absl::DataLossError(absl::StrCat("reading '", path, "' failed")));
  return grpc::Status::OK;
}

}  // namespace

AtlasServiceImpl::AtlasServiceImpl(Coordinator& coordinator, const AccessPolicy& access,
                                   std::shared_ptr<spdlog::logger> logger, int64_t started_unix_ms,
                                   const Params& params)
    : coordinator_(coordinator),
      access_(access),
      logger_(std::move(logger)),
      started_unix_ms_(started_unix_ms),
      uploads_(params.max_concurrent_uploads),
      watchers_(params.max_watchers) {}

absl::StatusOr<Caller> AtlasServiceImpl::Admit(const grpc::ServerContextBase& context,
                                               std::string_view method) const {
  std::optional<std::string_view> authorization;
  const auto& metadata = context.client_metadata();
  if (const auto found = metadata.find("authorization"); found != metadata.end()) {
    authorization = std::string_view(found->second.data(), found->second.size());
  }
  auto caller = access_.Admit(method, authorization);
  if (!caller.ok()) {
    logger_->warn("event=access_refused method={} peer={} code={} error=\"{}\"", method,
                  context.peer(), absl::StatusCodeToString(caller.status().code()),
                  common::Printable(std::string(caller.status().message())));
  }
  return caller;
}

grpc::Status AtlasServiceImpl::UploadSubmap(grpc::ServerContext* context,
                                            grpc::ServerReader<v1::UploadSubmapRequest>* reader,
                                            v1::UploadSubmapResponse* response) {
  auto caller = Admit(*context, "UploadSubmap");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  // Each open upload holds a server thread and its bytes: their number is capped.
  if (!uploads_.TryTake()) {
    return ToGrpcStatus(absl::ResourceExhaustedError(
        absl::StrCat("too many uploads in progress (max_concurrent_uploads ", uploads_.max_open(),
                     "); retry later")));
  }
  const std::unique_ptr<StreamSlots, void (*)(StreamSlots*)> slot(
      &uploads_, [](StreamSlots* slots) { slots->Give(); });
  v1::UploadSubmapRequest message;
  if (!reader->Read(&message)) return Invalid("upload stream is empty: send the header first");
  if (!message.has_header()) return Invalid("the first upload message must be the header");
  const v1::UploadHeader header = message.header();
  if (auto owner = CheckOwner(*caller, header.robot_id()); !owner.ok()) {
    return ToGrpcStatus(owner);
  }
  if (auto size = coordinator_.CheckUploadSize(header.total_bytes()); !size.ok()) {
    return ToGrpcStatus(size);
  }
  storage::SubmapRecord submap;
  submap.robot_id = header.robot_id();
  submap.submap_id = header.submap_id();
  auto format = FileFormatFromProto(header.format(), "header.format");
  if (!format.ok()) return ToGrpcStatus(format.status());
  submap.format = *format;
  if (auto status = ApplyPoseHint(header.pose(), &submap); !status.ok()) {
    return ToGrpcStatus(status);
  }

  std::string bytes;
  if (header.total_bytes() > 0) bytes.reserve(header.total_bytes());
  while (reader->Read(&message)) {
    if (message.has_header()) return Invalid("a second header arrived in the upload stream");
    // Enforced as chunks arrive: an oversized upload is refused before it is all in memory.
    if (auto size = coordinator_.CheckUploadSize(bytes.size() + message.chunk().size());
        !size.ok()) {
      return ToGrpcStatus(size);
    }
    bytes.append(message.chunk());
  }
  // A stream that ended because the client cancelled stores nothing, however much arrived.
  if (auto stop = CallStop(*context)(); !stop.ok()) return ToGrpcStatus(stop);
  if (header.total_bytes() > 0 && bytes.size() != header.total_bytes()) {
    return Invalid(absl::StrCat("header announced ", header.total_bytes(), " bytes but ",
                                bytes.size(), " arrived"));
  }
  auto inserted = coordinator_.Upload(std::move(submap), std::move(bytes), CallStop(*context));
  if (!inserted.ok()) {
    logger_->info("event=upload_refused submap_id={} code={} error=\"{}\"",
                  common::Printable(header.submap_id()),
                  absl::StatusCodeToString(inserted.status().code()),
                  common::Printable(std::string(inserted.status().message())));
    return ToGrpcStatus(inserted.status());
  }
  response->set_submap_id(inserted->submap.submap_id);
  response->set_version(inserted->submap.version);
  response->set_job_id(inserted->job.job_id);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::DeleteSubmap(grpc::ServerContext* context,
                                            const v1::DeleteSubmapRequest* request,
                                            v1::DeleteSubmapResponse* response) {
  auto caller = Admit(*context, "DeleteSubmap");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto deleted = coordinator_.Delete(request->submap_id(), ConfinedRobot(*caller));
  if (!deleted.ok()) return ToGrpcStatus(deleted.status());
  response->set_deleted_versions(deleted->versions);
  response->set_deleted_edges(deleted->edges);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::ListSubmaps(grpc::ServerContext* context,
                                           const v1::ListSubmapsRequest* request,
                                           v1::ListSubmapsResponse* response) {
  auto caller = Admit(*context, "ListSubmaps");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  if (auto status = CheckOptionalId(request->robot_id(), "robot_id"); !status.ok()) {
    return ToGrpcStatus(status);
  }
  auto graph = coordinator_.Graph();
  if (!graph.ok()) return ToGrpcStatus(graph.status());
  for (const auto& node : (*graph)->nodes) {
    if (!request->robot_id().empty() && node.submap.robot_id != request->robot_id()) continue;
    *response->add_submaps() = SubmapInfoToProto(node.submap, node.component_id);
  }
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::GetSubmap(grpc::ServerContext* context,
                                         const v1::GetSubmapRequest* request,
                                         grpc::ServerWriter<v1::GetSubmapResponse>* writer) {
  auto caller = Admit(*context, "GetSubmap");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto stored = coordinator_.GetSubmap(request->submap_id(), request->version());
  if (!stored.ok()) return ToGrpcStatus(stored.status());
  auto graph = coordinator_.Graph();
  if (!graph.ok()) return ToGrpcStatus(graph.status());
  std::string component_id;
  if (const auto* node = (*graph)->FindNode(request->submap_id())) {
    component_id = node->component_id;
  }
  v1::GetSubmapResponse message;
  *message.mutable_info() = SubmapInfoToProto(stored->first, component_id);
  if (!writer->Write(message)) return ClientGone();
  return WriteChunks(stored->second, *context, writer);
}

grpc::Status AtlasServiceImpl::QueryRegion(grpc::ServerContext* context,
                                           const v1::QueryRegionRequest* request,
                                           grpc::ServerWriter<v1::QueryRegionResponse>* writer) {
  auto caller = Admit(*context, "QueryRegion");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  if (!request->has_box()) return Invalid("box is required");
  auto box = BoxFromProto(request->box(), "box");
  if (!box.ok()) return ToGrpcStatus(box.status());
  RegionQuery query;
  query.box = *box;
  query.reference_submap_id = request->reference_submap_id();
  query.resolution = request->resolution();
  if (request->format() != v1::OCTREE_FORMAT_UNSPECIFIED) {
    auto format = FileFormatFromProto(request->format(), "format");
    if (!format.ok()) return ToGrpcStatus(format.status());
    query.format = *format;
  }
  const auto start = std::chrono::steady_clock::now();
  auto region = coordinator_.QueryRegion(query, CallStop(*context));
  if (!region.ok()) {
    logger_->info("event=region_refused code={} error=\"{}\"",
                  absl::StatusCodeToString(region.status().code()),
                  common::Printable(std::string(region.status().message())));
    return ToGrpcStatus(region.status());
  }
  logger_->info("event=region reference={} parts={} nodes={} bytes={} ms={}",
                region->reference_submap_id, region->submap_ids.size(), region->node_count,
                region->bytes.size(), MillisecondsSince(start));
  v1::QueryRegionResponse message;
  v1::RegionInfo* info = message.mutable_info();
  info->set_reference_submap_id(region->reference_submap_id);
  info->set_component_id(region->component_id);
  for (const auto& id : region->submap_ids) info->add_submap_ids(id);
  info->set_resolution(region->resolution);
  info->set_node_count(region->node_count);
  info->set_format(FileFormatToProto(region->format));
  info->set_total_bytes(region->bytes.size());
  if (!writer->Write(message)) return ClientGone();
  return WriteChunks(region->bytes, *context, writer);
}

grpc::Status AtlasServiceImpl::QueryGrid2D(grpc::ServerContext* context,
                                           const v1::QueryGrid2DRequest* request,
                                           grpc::ServerWriter<v1::QueryGrid2DResponse>* writer) {
  auto caller = Admit(*context, "QueryGrid2D");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto query = GridQueryFromProto(*request);
  if (!query.ok()) return ToGrpcStatus(query.status());
  const auto start = std::chrono::steady_clock::now();
  auto grid = coordinator_.QueryGrid(*query, CallStop(*context));
  if (!grid.ok()) {
    logger_->info("event=grid_refused code={} error=\"{}\"",
                  absl::StatusCodeToString(grid.status().code()),
                  common::Printable(std::string(grid.status().message())));
    return ToGrpcStatus(grid.status());
  }
  const alignment::GridFrame& frame = grid->grid.frame;
  logger_->info("event=grid reference={} parts={} cells={}x{} occupied={} free={} ms={}",
                grid->reference_submap_id, grid->submaps.size(), frame.width, frame.height,
                grid->grid.occupied_cells, grid->grid.free_cells, MillisecondsSince(start));
  v1::QueryGrid2DResponse message;
  *message.mutable_info() = GridInfoToProto(*grid);
  if (!writer->Write(message)) return ClientGone();
  const int rows = RowsPerMessage(*grid, *query, kChunkBytes);
  for (int first = 0; first < frame.height; first += rows) {
    if (context->IsCancelled()) return ToGrpcStatus(absl::CancelledError("cancelled"));
    *message.mutable_rows() = GridRowsToProto(*grid, *query, first, rows);
    if (!writer->Write(message)) return ClientGone();
  }
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::GetGraph(grpc::ServerContext* context,
                                        const v1::GetGraphRequest* /*request*/,
                                        v1::GetGraphResponse* response) {
  auto caller = Admit(*context, "GetGraph");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto graph = coordinator_.Graph();
  if (!graph.ok()) return ToGrpcStatus(graph.status());
  *response = GraphToProto(**graph);
  response->set_dot(WriteDot(**graph));
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::GetJob(grpc::ServerContext* context,
                                      const v1::GetJobRequest* request, v1::Job* response) {
  auto caller = Admit(*context, "GetJob");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto job = coordinator_.GetJob(request->job_id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  *response = JobToProto(*job);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::ListJobs(grpc::ServerContext* context,
                                        const v1::ListJobsRequest* request,
                                        v1::ListJobsResponse* response) {
  auto caller = Admit(*context, "ListJobs");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto jobs = coordinator_.ListJobs(request->active_only());
  if (!jobs.ok()) return ToGrpcStatus(jobs.status());
  for (const auto& job : *jobs) *response->add_jobs() = JobToProto(job);
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::Job>* AtlasServiceImpl::WatchJobs(
    grpc::CallbackServerContext* context, const v1::WatchJobsRequest* request) {
  auto caller = Admit(*context, "WatchJobs");
  if (!caller.ok()) return JobWatch::Refuse(ToGrpcStatus(caller.status()));
  return JobWatch::Start(coordinator_, watchers_, request->job_id());
}

grpc::Status AtlasServiceImpl::GetStatus(grpc::ServerContext* context,
                                         const v1::GetStatusRequest* /*request*/,
                                         v1::GetStatusResponse* response) {
  auto caller = Admit(*context, "GetStatus");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto status = coordinator_.Status();
  if (!status.ok()) return ToGrpcStatus(status.status());
  response->set_version(ATLAS_VERSION);
  response->set_submap_count(status->counts.submaps);
  response->set_edge_count(status->counts.edges);
  response->set_component_count(status->components);
  response->set_queued_jobs(status->queued_jobs);
  response->set_running_jobs(status->running_jobs);
  response->set_worker_threads(static_cast<uint32_t>(coordinator_.workers()));
  response->set_cache_bytes(coordinator_.cache().bytes());
  response->set_cache_capacity_bytes(coordinator_.cache().capacity_bytes());
  response->set_prepared_cache_bytes(coordinator_.prepared().bytes());
  response->set_threads_per_alignment(
      static_cast<uint32_t>(coordinator_.params().jobs.threads_per_alignment));
  response->set_started_unix_ms(started_unix_ms_);
  FillNodeStatus(*status,
                 std::chrono::duration_cast<std::chrono::milliseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count(),
                 *response);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::ListEdges(grpc::ServerContext* context,
                                         const v1::ListEdgesRequest* request,
                                         v1::ListEdgesResponse* response) {
  auto caller = Admit(*context, "ListEdges");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto edges = coordinator_.ListEdges(request->submap_id());
  if (!edges.ok()) return ToGrpcStatus(edges.status());
  const std::shared_ptr<const GraphModel> graph = coordinator_.view().Snapshot();
  for (const auto& edge : *edges) {
    *response->add_edges() = EdgeToProto(edge, graph->SuspectOf(edge.edge_id));
  }
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::RejectEdge(grpc::ServerContext* context,
                                          const v1::EdgeIdRequest* request,
                                          v1::GraphEdge* response) {
  auto caller = Admit(*context, "RejectEdge");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto edge = coordinator_.RejectEdge(request->edge_id());
  if (!edge.ok()) return ToGrpcStatus(edge.status());
  *response = EdgeToProto(*edge);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::PinEdge(grpc::ServerContext* context,
                                       const v1::EdgeIdRequest* request, v1::GraphEdge* response) {
  auto caller = Admit(*context, "PinEdge");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto edge = coordinator_.PinEdge(request->edge_id());
  if (!edge.ok()) return ToGrpcStatus(edge.status());
  *response = EdgeToProto(*edge);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::LinkSubmaps(grpc::ServerContext* context,
                                           const v1::LinkSubmapsRequest* request,
                                           v1::GraphEdge* response) {
  auto caller = Admit(*context, "LinkSubmaps");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  if (!request->has_t_from_to()) return Invalid("t_from_to is required (16 numbers, row-major)");
  auto T_from_to = RigidMatrixFromProto(request->t_from_to(), "t_from_to");
  if (!T_from_to.ok()) return ToGrpcStatus(T_from_to.status());
  auto edge =
      coordinator_.LinkSubmaps(request->from_submap_id(), request->to_submap_id(), *T_from_to);
  if (!edge.ok()) return ToGrpcStatus(edge.status());
  *response = EdgeToProto(*edge);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::Realign(grpc::ServerContext* context,
                                       const v1::SubmapIdRequest* request, v1::Job* response) {
  auto caller = Admit(*context, "Realign");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto job = coordinator_.Realign(request->submap_id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  *response = JobToProto(*job);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::SetAnchor(grpc::ServerContext* context,
                                         const v1::SubmapIdRequest* request,
                                         v1::Component* response) {
  auto caller = Admit(*context, "SetAnchor");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  auto component = coordinator_.SetAnchor(request->submap_id());
  if (!component.ok()) return ToGrpcStatus(component.status());
  *response = ComponentToProto(*component);
  return grpc::Status::OK;
}

grpc::Status AtlasServiceImpl::Backup(grpc::ServerContext* context,
                                      const v1::BackupRequest* /*request*/,
                                      grpc::ServerWriter<v1::BackupChunk>* writer) {
  auto caller = Admit(*context, "Backup");
  if (!caller.ok()) return ToGrpcStatus(caller.status());
  const alignment::StopCheck call_stop = CallStop(*context);
  auto copy = coordinator_.Backup(call_stop);
  if (!copy.ok()) {
    logger_->warn("event=backup_refused code={} error=\"{}\"",
                  absl::StatusCodeToString(copy.status().code()),
                  common::Printable(std::string(copy.status().message())));
    return ToGrpcStatus(copy.status());
  }
  v1::BackupChunk message;
  message.mutable_info()->set_byte_size(copy->report.bytes);
  message.mutable_info()->set_schema_version(static_cast<uint32_t>(copy->schema_version));
  if (!writer->Write(message)) return ClientGone();
  // A shutdown (StopBackups, at once), a cancellation or the deadline ends the stream at its next
  // chunk: the copy is dropped rather than holding the server up.
  const alignment::StopCheck stop = [this, &call_stop]() -> absl::Status {
    if (coordinator_.backups_stopped()) return absl::UnavailableError("atlasd is shutting down");
    return call_stop();
  };
  return StreamFileChunks(copy->file->path(), stop, writer);
}

}  // namespace atlas::server
