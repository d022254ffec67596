// libFuzzer target: any bytes as a QueryRegionRequest. The request goes through the steps the
// gRPC handler takes (box, format) and then the region service over a real in-memory atlas of
// two small real submaps of different resolutions, joined by a rotated edge. A region that is
// answered must decode as the requested format at the reported resolution, hold only voxels
// inside the box (give or take a voxel) and name only stored submaps; a refusal must name what
// was wrong.
#include <google/protobuf/stubs/logging.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "atlas/server/atlas_view.h"
#include "atlas/server/conversions.h"
#include "atlas/server/locked_db.h"
#include "atlas/server/octree_cache.h"
#include "atlas/server/region_service.h"
#include "atlas/v1/atlas.pb.h"
#include "fuzz_support.h"

namespace {

namespace alignment = atlas::alignment;
namespace server = atlas::server;
namespace storage = atlas::storage;

struct Fixture {
  // Never deleted: the fuzzer exits from inside a run.
  server::LockedDb* db = nullptr;
  server::OctreeCache* cache = nullptr;
  server::AtlasView* view = nullptr;
  server::RegionService* regions = nullptr;
};
Fixture fixture;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_region_query: %s\n", what.c_str());
  std::abort();
}

void CheckRefusal(const absl::Status& status, const char* step) {
  if (status.message().empty()) Fail(std::string(step) + " refused without a message");
}

// Stores the crop of a test/data map as submap `id` of robot r1, the way an upload would.
void StoreCrop(storage::AtlasDb& db, const std::string& map, const std::string& id) {
  const std::string bytes = atlas::fuzz::CropBytes(std::string(ATLAS_TEST_DATA_DIR) + "/" + map,
                                                   0.6, alignment::OctreeFormat::kBinary);
  auto tree = alignment::DecodeOctree(bytes, alignment::OctreeFormat::kBinary);
  if (!tree.ok()) Fail(tree.status().ToString());
  const alignment::OctreeSummary summary = alignment::Summarize(**tree);
  storage::SubmapRecord submap;
  submap.robot_id = "r1";
  submap.submap_id = id;
  submap.resolution = summary.resolution;
  submap.node_count = summary.node_count;
  submap.bounding_box = server::AxisBoxFromBox(summary.known_bounds);
  auto inserted = db.InsertSubmapVersion(submap, bytes, /*queue_job=*/false);
  if (!inserted.ok()) Fail(inserted.status().ToString());
}

void StoreAtlas(storage::AtlasDb& db) {
  StoreCrop(db, "geb079.bt", "a");  // 8 cm
  StoreCrop(db, "fr_079.bt", "b");  // 5 cm
  storage::EdgeRecord edge;
  edge.from_submap_id = "a";
  edge.to_submap_id = "b";
  const alignment::Transform T_a_b =
      Eigen::Translation3d(0.3, -0.2, 0.1) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  edge.T_from_to = T_a_b.matrix();
  edge.method = "relative";
  auto inserted = db.InsertEdge(edge);
  if (!inserted.ok()) Fail(inserted.status().ToString());
}

void CheckRegion(const server::RegionQuery& query, const server::RegionResult& region) {
  auto tree = alignment::DecodeOctree(region.bytes, server::CodecFormat(query.format));
  if (!tree.ok()) Fail("region bytes do not decode: " + tree.status().ToString());
  if ((*tree)->getResolution() != region.resolution) Fail("region resolution differs from reply");
  if (query.resolution > 0 && region.resolution != query.resolution) {
    Fail("region resolution differs from the requested one");
  }
  for (const std::string& id : region.submap_ids) {
    if (id != "a" && id != "b") Fail("region names a submap that is not stored: " + id);
  }
  const alignment::Box known = alignment::Summarize(**tree).known_bounds;
  if (known.Empty()) return;
  const double slack = 1.01 * region.resolution;
  const bool inside = (known.min.array() >= query.box.min.array() - slack).all() &&
                      (known.max.array() <= query.box.max.array() + slack).all();
  if (!inside) Fail("region holds voxels outside the box");
}

void QueryOne(const atlas::v1::QueryRegionRequest& request) {
  if (!request.has_box()) return;  // the handler refuses: box is required
  auto box = server::BoxFromProto(request.box(), "box");
  if (!box.ok()) return CheckRefusal(box.status(), "box");
  server::RegionQuery query;
  query.box = *box;
  query.reference_submap_id = request.reference_submap_id();
  query.resolution = request.resolution();
  if (request.format() != atlas::v1::OCTREE_FORMAT_UNSPECIFIED) {
    auto format = server::FileFormatFromProto(request.format(), "format");
    if (!format.ok()) return CheckRefusal(format.status(), "format");
    query.format = *format;
  }
  auto region = fixture.regions->Query(query);
  if (!region.ok()) return CheckRefusal(region.status(), "region query");
  CheckRegion(query, *region);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  // Ids that are not UTF-8 are part of the input space; protobuf would log each one.
  google::protobuf::SetLogHandler(nullptr);
  auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{":memory:"});
  if (!db.ok()) Fail(db.status().ToString());
  StoreAtlas(**db);
  fixture.db = new server::LockedDb(std::move(*db));
  fixture.cache = new server::OctreeCache(server::OctreeCache::Params{});
  // No background placement: each run does the same work for the same input.
  server::RegionService::Params params;
  params.threads = 1;
  params.place_parts = false;
  fixture.view = new server::AtlasView();
  const absl::Status published =
      fixture.db->With([](storage::AtlasDb& db) { return fixture.view->Refresh(db); });
  if (!published.ok()) Fail(published.ToString());
  fixture.regions = new server::RegionService(*fixture.db, *fixture.cache, *fixture.view, params);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  atlas::v1::QueryRegionRequest request;
  if (request.ParseFromArray(data, static_cast<int>(size))) QueryOne(request);
  return 0;
}
