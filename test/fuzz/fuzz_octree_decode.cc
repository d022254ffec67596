// libFuzzer target: any bytes as an uploaded octree file, decoded as .bt and as .ot by the codec
// the server runs on every upload. Bytes that decode must survive the round trip: encoded and
// decoded again they give a tree of the same resolution, node count and bounds, and encoding is
// deterministic. Bytes that do not decode must be refused with a message.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "atlas/alignment/octree_codec.h"

namespace {

using atlas::alignment::OctreeFormat;

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "fuzz_octree_decode: %s\n", what);
  std::abort();
}

bool SameBounds(const atlas::alignment::Box& a, const atlas::alignment::Box& b) {
  return a.Empty() == b.Empty() && (a.Empty() || (a.min == b.min && a.max == b.max));
}

void CheckRoundTrip(const octomap::OcTree& tree, OctreeFormat format) {
  const atlas::alignment::OctreeSummary summary = atlas::alignment::Summarize(tree);
  const std::string encoded = atlas::alignment::EncodeOctree(tree, format);
  auto again = atlas::alignment::DecodeOctree(encoded, format);
  if (!again.ok()) Fail("a decoded tree, encoded again, does not decode");
  const atlas::alignment::OctreeSummary summary_again = atlas::alignment::Summarize(**again);
  if (summary_again.resolution != summary.resolution) Fail("resolution changed in round trip");
  if (summary_again.node_count != summary.node_count) Fail("node count changed in round trip");
  if (summary_again.leaf_count != summary.leaf_count) Fail("leaf count changed in round trip");
  if (!SameBounds(summary_again.known_bounds, summary.known_bounds)) {
    Fail("known bounds changed in round trip");
  }
  if (atlas::alignment::EncodeOctree(**again, format) != encoded) Fail("encoding is not stable");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const OctreeFormat format : {OctreeFormat::kBinary, OctreeFormat::kFull}) {
    auto tree = atlas::alignment::DecodeOctree(bytes, format);
    if (!tree.ok()) {
      if (tree.status().message().empty()) Fail("refused without a message");
      continue;
    }
    CheckRoundTrip(**tree, format);
  }
  return 0;
}
