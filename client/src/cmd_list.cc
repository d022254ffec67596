// atlasctl list [--json] [--robot R]
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "absl/strings/str_format.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

struct ListOptions {
  std::string robot;
  bool json = false;
};

const char* FormatName(v1::OctreeFormat f) {
  switch (f) {
    case v1::OCTREE_FORMAT_BT:
      return "bt";
    case v1::OCTREE_FORMAT_OT:
      return "ot";
    default:
      return "unspecified";
  }
}

nlohmann::json PoseHintJson(const v1::PoseHint& hint) {
  auto matrix = [](const v1::Matrix4& m) {
    nlohmann::json a = nlohmann::json::array();
    for (const double v : m.m()) a.push_back(v);
    return a;
  };
  switch (hint.hint_case()) {
    case v1::PoseHint::kRelative:
      return {{"type", "relative"},
              {"reference", hint.relative().reference_submap_id()},
              {"transform", matrix(hint.relative().t_reference_submap())}};
    case v1::PoseHint::kOdometry:
      return {{"type", "odometry"}, {"transform", matrix(hint.odometry().t_odom_submap())}};
    default:
      return {{"type", "unknown"}};
  }
}

nlohmann::json SubmapJson(const v1::SubmapInfo& s) {
  const v1::Box& b = s.bounding_box();
  return {{"id", s.submap_id()},
          {"robot", s.robot_id()},
          {"version", s.version()},
          {"format", FormatName(s.format())},
          {"resolution", s.resolution()},
          {"nodes", s.node_count()},
          {"bytes", s.byte_size()},
          {"bbox",
           {{"min", {b.min().x(), b.min().y(), b.min().z()}},
            {"max", {b.max().x(), b.max().y(), b.max().z()}}}},
          {"component", s.component_id()},
          {"uploaded_unix_ms", s.uploaded_unix_ms()},
          {"uploaded", FormatUnixMs(s.uploaded_unix_ms())},
          {"pose_hint", PoseHintJson(s.pose_hint())}};
}

int RunList(const GlobalOptions& globals, const ListOptions& o) {
  std::unique_ptr<AtlasClient> client = MakeClient(globals);
  absl::StatusOr<std::vector<v1::SubmapInfo>> submaps = client->ListSubmaps(o.robot);
  if (!submaps.ok()) return ReportError("list", submaps.status());
  if (o.json) {
    nlohmann::json root = {{"submaps", nlohmann::json::array()}};
    for (const v1::SubmapInfo& s : *submaps) root["submaps"].push_back(SubmapJson(s));
    std::cout << root.dump(2) << std::endl;
    return kExitOk;
  }
  // Column widths follow the content so that long ids stay aligned.
  std::vector<std::vector<std::string>> rows;
  rows.push_back(
      {"ID", "ROBOT", "VERSION", "RES", "NODES", "BBOX (min .. max, m)", "COMPONENT", "UPLOADED"});
  for (const v1::SubmapInfo& s : *submaps) {
    const v1::Box& b = s.bounding_box();
    rows.push_back({s.submap_id(), s.robot_id(), absl::StrFormat("%u", s.version()),
                    absl::StrFormat("%.3g", s.resolution()), absl::StrFormat("%u", s.node_count()),
                    absl::StrFormat("(%.1f,%.1f,%.1f)..(%.1f,%.1f,%.1f)", b.min().x(), b.min().y(),
                                    b.min().z(), b.max().x(), b.max().y(), b.max().z()),
                    s.component_id(), FormatUnixMs(s.uploaded_unix_ms())});
  }
  for (const std::string& line : TableLines(rows)) std::cout << line << "\n";
  std::cout.flush();
  return kExitOk;
}

}  // namespace

void AddListCommand(CLI::App& app, const GlobalOptions& globals, CommandOutcome& outcome) {
  auto options = std::make_shared<ListOptions>();
  CLI::App* cmd = app.add_subcommand("list", "List the stored submaps (latest versions)");
  cmd->add_option("--robot", options->robot, "Only this robot's submaps");
  cmd->add_flag("--json", options->json, "JSON: {\"submaps\": [...]}");
  cmd->callback([&globals, &outcome, options] { outcome.exit_code = RunList(globals, *options); });
}

}  // namespace atlas::client
