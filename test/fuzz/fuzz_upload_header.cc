// libFuzzer target: any bytes as the first message of an UploadSubmap stream. The header goes
// through the steps the gRPC handler takes (format, pose hint) and then the coordinator's upload
// into a real in-memory atlas, with a small real submap as the octree bytes. An upload that is
// acknowledged must read back with the same ids, hint and bytes, and delete cleanly; a refusal
// must name what was wrong.
#include <google/protobuf/stubs/logging.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "atlas/server/conversions.h"
#include "atlas/server/coordinator.h"
#include "atlas/v1/atlas.pb.h"
#include "fuzz_support.h"

namespace {

using atlas::server::Coordinator;
namespace storage = atlas::storage;

// The submap every relative hint may refer to; inputs that would replace it are skipped.
constexpr char kReferenceId[] = "ref";

struct Fixture {
  Coordinator* coordinator = nullptr;  // never deleted: pool threads may run at exit
  std::string body_bt;
  std::string body_ot;
};
Fixture fixture;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_upload_header: %s\n", what.c_str());
  std::abort();
}

void CheckRefusal(const absl::Status& status, const char* step) {
  if (status.message().empty()) Fail(std::string(step) + " refused without a message");
}

void CheckStored(const storage::SubmapRecord& sent, const std::string& body) {
  auto stored = fixture.coordinator->GetSubmap(sent.submap_id, 0);
  if (!stored.ok()) Fail("acknowledged upload not found: " + stored.status().ToString());
  const storage::SubmapRecord& record = stored->first;
  if (record.submap_id != sent.submap_id || record.robot_id != sent.robot_id) {
    Fail("stored ids differ from the header's");
  }
  if (record.hint_kind != sent.hint_kind || record.hint_reference_id != sent.hint_reference_id ||
      record.hint_transform != sent.hint_transform) {
    Fail("stored pose hint differs from the header's");
  }
  if (stored->second != body) Fail("stored bytes differ from the uploaded bytes");
  auto deleted = fixture.coordinator->Delete(sent.submap_id);
  if (!deleted.ok())
    Fail("delete of an acknowledged upload failed: " + deleted.status().ToString());
}

void UploadOne(const atlas::v1::UploadHeader& header) {
  storage::SubmapRecord submap;
  submap.robot_id = header.robot_id();
  submap.submap_id = header.submap_id();
  auto format = atlas::server::FileFormatFromProto(header.format(), "header.format");
  if (!format.ok()) return CheckRefusal(format.status(), "format");
  submap.format = *format;
  if (auto hint = atlas::server::ApplyPoseHint(header.pose(), &submap); !hint.ok()) {
    return CheckRefusal(hint, "pose hint");
  }
  if (submap.submap_id == kReferenceId) return;

  const std::string& body =
      submap.format == storage::OctreeFileFormat::kOt ? fixture.body_ot : fixture.body_bt;
  // The handler refuses a stream whose length differs from the announced one.
  if (header.total_bytes() > 0 && header.total_bytes() != body.size()) return;
  auto inserted = fixture.coordinator->Upload(submap, body);
  if (!inserted.ok()) return CheckRefusal(inserted.status(), "upload");
  CheckStored(submap, body);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // Ids that are not UTF-8 are part of the input space; protobuf would log each one.
  google::protobuf::SetLogHandler(nullptr);
  const std::string map = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
  fixture.body_bt = atlas::fuzz::CropBytes(map, 0.4, atlas::alignment::OctreeFormat::kBinary);
  fixture.body_ot = atlas::fuzz::CropBytes(map, 0.4, atlas::alignment::OctreeFormat::kFull);
  auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{":memory:"});
  if (!db.ok()) Fail(db.status().ToString());
  auto logger =
      std::make_shared<spdlog::logger>("fuzz", std::make_shared<spdlog::sinks::null_sink_mt>());
  auto aligner = atlas::alignment::Aligner::Create(atlas::alignment::AlignerParams{});
  if (!aligner.ok()) Fail(aligner.status().ToString());
  fixture.coordinator =
      new Coordinator(Coordinator::Params{}, std::move(*db), std::move(*aligner), logger);
  if (auto started = fixture.coordinator->Start(); !started.ok()) Fail(started.ToString());
  storage::SubmapRecord reference;
  reference.robot_id = "r0";
  reference.submap_id = kReferenceId;
  auto stored = fixture.coordinator->Upload(reference, fixture.body_bt);
  if (!stored.ok()) Fail(stored.status().ToString());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  atlas::v1::UploadSubmapRequest message;
  if (message.ParseFromArray(data, static_cast<int>(size)) && message.has_header()) {
    UploadOne(message.header());
  }
  return 0;
}
