#include "atlas/server/job_watch.h"

#include "absl/strings/str_cat.h"
#include "atlas/server/conversions.h"
#include "atlas/server/error_mapping.h"

namespace atlas::server {
namespace {

class RefusedWatch final : public grpc::ServerWriteReactor<v1::Job> {
 public:
  explicit RefusedWatch(const grpc::Status& status) { Finish(status); }
  void OnDone() override { delete this; }
};

}  // namespace

grpc::ServerWriteReactor<v1::Job>* JobWatch::Refuse(const grpc::Status& status) {
  return new RefusedWatch(status);
}

grpc::ServerWriteReactor<v1::Job>* JobWatch::Start(Coordinator& coordinator, StreamSlots& slots,
                                                   uint64_t job_id) {
  auto* watch = new JobWatch(coordinator, slots, job_id);
  watch->Begin();
  return watch;
}

JobWatch::JobWatch(Coordinator& coordinator, StreamSlots& slots, uint64_t job_id)
    : coordinator_(coordinator), slots_(slots), job_id_(job_id) {}

void JobWatch::Begin() {
  if (!slots_.TryTake()) {
    std::lock_guard<std::mutex> lock(mutex_);
    EndLocked(ToGrpcStatus(absl::ResourceExhaustedError(absl::StrCat(
        "too many WatchJobs streams open (max_watchers ", slots_.max_open(), "); retry later"))));
    return;
  }
  holds_slot_ = true;
  // Subscribed before the jobs are read: a change in between is sent twice, never missed.
  subscription_ = coordinator_.events().Subscribe(this);
  subscribed_ = true;
  std::deque<v1::Job> first;
  absl::Status read = absl::OkStatus();
  if (job_id_ != 0) {
    auto job = coordinator_.GetJob(job_id_);
    if (job.ok()) first.push_back(JobToProto(*job));
    read = job.status();
  } else {
    auto jobs = coordinator_.ListJobs(false);
    if (jobs.ok()) {
      for (const auto& job : *jobs) first.push_back(JobToProto(job));
    }
    read = jobs.status();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!read.ok()) {
    EndLocked(ToGrpcStatus(read));
    return;
  }
  queue_.insert(queue_.begin(), first.begin(), first.end());
  ready_ = true;
  WriteNextLocked();
}

void JobWatch::WriteNextLocked() {
  if (finished_ || writing_) return;
  if (end_ && (discard_queue_ || queue_.empty())) {
    finished_ = true;
    queue_.clear();
    Finish(*end_);
    return;
  }
  if (!ready_ || queue_.empty()) return;
  in_flight_ = std::move(queue_.front());
  queue_.pop_front();
  writing_ = true;
  StartWrite(&in_flight_);
}

void JobWatch::EndLocked(const grpc::Status& status, bool drain_first) {
  if (!end_) end_ = status;
  if (!drain_first) discard_queue_ = true;
  WriteNextLocked();
}

void JobWatch::OnWriteDone(bool ok) {
  std::lock_guard<std::mutex> lock(mutex_);
  writing_ = false;
  if (!ok) EndLocked(grpc::Status(grpc::StatusCode::CANCELLED, "the watcher went away"));
  WriteNextLocked();
}

void JobWatch::OnCancel() {
  std::lock_guard<std::mutex> lock(mutex_);
  // A write in flight fails now; the stream finishes once it is done.
  EndLocked(grpc::Status(grpc::StatusCode::CANCELLED, "the watcher cancelled"));
}

void JobWatch::OnDone() {
  // Unsubscribing waits for a change being delivered to this watch, so none arrives after.
  if (subscribed_) coordinator_.events().Unsubscribe(subscription_);
  if (holds_slot_) slots_.Give();
  delete this;
}

void JobWatch::OnJobChanged(const storage::JobRecord& job) {
  if (job_id_ != 0 && job.job_id != job_id_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (end_) return;
  if (queue_.size() >= kMaxQueuedChanges) {
    EndLocked(ToGrpcStatus(absl::ResourceExhaustedError(
        absl::StrCat("the watcher fell ", kMaxQueuedChanges, " job changes behind; watch again"))));
    return;
  }
  queue_.push_back(JobToProto(job));
  WriteNextLocked();
}

void JobWatch::OnEventsClosed() {
  std::lock_guard<std::mutex> lock(mutex_);
  EndLocked(grpc::Status(grpc::StatusCode::UNAVAILABLE, "atlasd is shutting down"),
            /*drain_first=*/true);
}

}  // namespace atlas::server
