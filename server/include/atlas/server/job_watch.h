// WatchJobs on gRPC's callback API, so that a watcher holds no server thread while it waits.
// A JobWatch subscribes to the job events first (so no change is missed), sends the jobs as
// they are (the one asked for, or all), then every change as it is published, one write in
// flight at a time. It ends with UNAVAILABLE when the server stops, RESOURCE_EXHAUSTED when
// the watcher cap is reached or the client reads too slowly to keep up, and deletes itself
// when gRPC is done with it.
//
// Thread safety: thread-safe. gRPC reactions and job events arrive on different threads.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "atlas/server/coordinator.h"
#include "atlas/server/job_events.h"
#include "atlas/server/stream_slots.h"
#include "atlas/v1/atlas.grpc.pb.h"

namespace atlas::server {

class JobWatch final : public grpc::ServerWriteReactor<v1::Job>, private JobEvents::Subscriber {
 public:
  // Changes a watcher may fall behind by before it is ended (its queue's bound).
  static constexpr size_t kMaxQueuedChanges = 4096;

  // Starts the stream for `job_id` (0 = every job). gRPC owns the result.
  static grpc::ServerWriteReactor<v1::Job>* Start(Coordinator& coordinator, StreamSlots& slots,
                                                  uint64_t job_id);
  // A stream refused before it started (its caller was not admitted): it ends at once with
  // `status`. gRPC owns the result.
  static grpc::ServerWriteReactor<v1::Job>* Refuse(const grpc::Status& status);

 private:
  JobWatch(Coordinator& coordinator, StreamSlots& slots, uint64_t job_id);
  void Begin();

  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;
  void OnJobChanged(const storage::JobRecord& job) override;
  void OnEventsClosed() override;

  // Starts the next write, or finishes once an end is pending and the queue drained (or
  // dropped). Never while a write is in flight.
  void WriteNextLocked();
  // Ends the stream with `status` (the first end asked for wins), after the queued jobs when
  // `drain_first`, else dropping them.
  void EndLocked(const grpc::Status& status, bool drain_first = false);

  Coordinator& coordinator_;
  StreamSlots& slots_;
  const uint64_t job_id_;
  bool holds_slot_ = false;
  bool subscribed_ = false;
  uint64_t subscription_ = 0;

  std::mutex mutex_;
  std::deque<v1::Job> queue_;
  v1::Job in_flight_;
  bool ready_ = false;  // the first jobs are queued: writing may start
  bool writing_ = false;
  bool finished_ = false;
  std::optional<grpc::Status> end_;
  bool discard_queue_ = false;
};

}  // namespace atlas::server
