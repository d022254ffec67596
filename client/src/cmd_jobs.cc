// atlasctl jobs [--active] [--wait] [--watch] [--json] [--timeout S]
#include <chrono>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

struct JobsOptions {
  bool active_only = false;
  bool wait = false;
  bool watch = false;
  bool json = false;
  double timeout_seconds = 600.0;
};

const char* StateName(v1::JobState s) {
  switch (s) {
    case v1::JOB_STATE_QUEUED:
      return "queued";
    case v1::JOB_STATE_RUNNING:
      return "running";
    case v1::JOB_STATE_DONE:
      return "done";
    case v1::JOB_STATE_FAILED:
      return "failed";
    default:
      return "unspecified";
  }
}

const char* KindName(v1::JobKind kind) {
  return kind == v1::JOB_KIND_REALIGN ? "realign" : "upload";
}

bool IsActive(const v1::Job& job) {
  return job.state() == v1::JOB_STATE_QUEUED || job.state() == v1::JOB_STATE_RUNNING;
}

nlohmann::json JobJson(const v1::Job& j) {
  return {{"id", j.job_id()},
          {"submap", j.submap_id()},
          {"version", j.version()},
          {"kind", KindName(j.kind())},
          {"state", StateName(j.state())},
          {"stage", j.stage()},
          {"reason", j.reason()},
          {"created_unix_ms", j.created_unix_ms()},
          {"updated_unix_ms", j.updated_unix_ms()}};
}

// Returns the table as lines (no trailing newline) so the live view can count what it drew.
std::vector<std::string> JobTable(const std::vector<v1::Job>& jobs) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"ID", "SUBMAP", "VERSION", "STATE", "STAGE", "UPDATED", "REASON"});
  for (const v1::Job& j : jobs) {
    rows.push_back({absl::StrCat(j.job_id()), j.submap_id(), absl::StrCat(j.version()),
                    StateName(j.state()), j.stage(), FormatUnixMs(j.updated_unix_ms()),
                    j.reason()});
  }
  return TableLines(rows);
}

int PrintJobs(const std::vector<v1::Job>& jobs, bool json) {
  if (json) {
    nlohmann::json root = {{"jobs", nlohmann::json::array()}};
    for (const v1::Job& j : jobs) root["jobs"].push_back(JobJson(j));
    std::cout << root.dump(2) << std::endl;
  } else {
    for (const std::string& line : JobTable(jobs)) std::cout << line << "\n";
    std::cout.flush();
  }
  return kExitOk;
}

// Polls the active jobs: simple and independent of stream semantics; bounded by the timeout.
int Wait(AtlasClient& client, const JobsOptions& o) {
  constexpr auto kPoll = std::chrono::milliseconds(250);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::milliseconds(static_cast<int64_t>(o.timeout_seconds * 1000));
  while (true) {
    absl::StatusOr<std::vector<v1::Job>> active = client.ListJobs(/*active_only=*/true);
    if (!active.ok()) return ReportError("jobs", active.status());
    if (active->empty()) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      return ReportError("jobs", absl::DeadlineExceededError(absl::StrCat(
                                     active->size(), " job(s) still queued or running after ",
                                     o.timeout_seconds, " s")));
    }
    std::this_thread::sleep_for(kPoll);
  }
  absl::StatusOr<std::vector<v1::Job>> jobs = client.ListJobs(o.active_only);
  if (!jobs.ok()) return ReportError("jobs", jobs.status());
  return PrintJobs(*jobs, o.json);
}

std::string ChangeLine(const v1::Job& j) {
  std::string line = absl::StrCat("job ", j.job_id(), " ", j.submap_id(), " v", j.version(), " ",
                                  StateName(j.state()));
  if (!j.stage().empty()) absl::StrAppend(&line, " stage=", j.stage());
  if (!j.reason().empty() && !IsActive(j)) absl::StrAppend(&line, " reason=", j.reason());
  return line;
}

int Watch(AtlasClient& client, const JobsOptions& o) {
  absl::StatusOr<std::vector<v1::Job>> initial = client.ListJobs(/*active_only=*/true);
  if (!initial.ok()) return ReportError("jobs", initial.status());
  const bool tty = StdoutIsTty();
  if (initial->empty()) {
    std::cout << "no active jobs" << std::endl;
    return kExitOk;
  }
  std::map<uint64_t, v1::Job> jobs;
  for (const v1::Job& j : *initial) jobs[j.job_id()] = j;
  size_t drawn_lines = 0;
  size_t finished = 0;
  auto draw = [&] {
    std::vector<v1::Job> active;
    for (const auto& [id, j] : jobs) {
      if (IsActive(j)) active.push_back(j);
    }
    std::vector<std::string> lines = JobTable(active);
    lines.push_back(absl::StrCat(active.size(), " active, ", finished,
                                 " finished since start (Ctrl-C to stop)"));
    // ANSI: move the cursor up over the last table and clear to the end of the screen.
    if (drawn_lines > 0) std::cout << "\x1b[" << drawn_lines << "A\x1b[J";
    for (const std::string& line : lines) std::cout << line << "\n";
    std::cout.flush();
    drawn_lines = lines.size();
  };
  if (tty) {
    draw();
  } else {
    for (const auto& [id, j] : jobs) std::cout << ChangeLine(j) << "\n";
    std::cout.flush();
  }
  absl::Status status = client.WatchJobs(0, o.timeout_seconds, [&](const v1::Job& j) {
    auto it = jobs.find(j.job_id());
    // Jobs that were already over when the watch began are part of the stream's first
    // snapshot; they are not news.
    if (it == jobs.end() && !IsActive(j)) return true;
    const bool changed = it == jobs.end() || it->second.state() != j.state() ||
                         it->second.stage() != j.stage() || it->second.reason() != j.reason();
    if (it != jobs.end() && IsActive(it->second) && !IsActive(j)) ++finished;
    jobs[j.job_id()] = j;
    if (changed) {
      if (tty) {
        draw();
      } else {
        std::cout << ChangeLine(j) << std::endl;
      }
    }
    for (const auto& [id, job] : jobs) {
      if (IsActive(job)) return true;
    }
    return false;
  });
  if (!status.ok()) return ReportError("jobs", status);
  return kExitOk;
}

int RunJobs(const GlobalOptions& globals, const JobsOptions& o) {
  if (!(o.timeout_seconds > 0)) return ReportUsage("jobs", "--timeout must be > 0 seconds");
  if (o.wait && o.watch) return ReportUsage("jobs", "--wait and --watch exclude each other");
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  if (o.wait) return Wait(*client, o);
  if (o.watch) return Watch(*client, o);
  absl::StatusOr<std::vector<v1::Job>> jobs = client->ListJobs(o.active_only);
  if (!jobs.ok()) return ReportError("jobs", jobs.status());
  return PrintJobs(*jobs, o.json);
}

}  // namespace

void AddJobsCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<JobsOptions>();
  CLI::App* cmd = app.add_subcommand("jobs", "List alignment jobs; wait for or watch them");
  cmd->add_flag("--active", options->active_only, "Only queued or running jobs");
  cmd->add_flag("--wait", options->wait, "Return once no job is queued or running");
  cmd->add_flag("--watch", options->watch, "Live view of the active jobs until none is left");
  cmd->add_flag("--json", options->json, "JSON: {\"jobs\": [...]}");
  cmd->add_option("--timeout", options->timeout_seconds, "Bound of --wait / --watch, seconds")
      ->capture_default_str();
  cmd->callback([&globals, &outcome, options] { outcome.exit_code = RunJobs(globals, *options); });
}

}  // namespace atlas::client
