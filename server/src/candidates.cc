#include "atlas/server/candidates.h"

#include <algorithm>

namespace atlas::server {
namespace {

bool ResolutionsCompatible(double a, double b) {
  if (a <= 0.0 || b <= 0.0) return false;
  return std::max(a, b) / std::min(a, b) <= kMaxResolutionRatio;
}

// Other components first, then known similarity (highest first), then newest upload first.
bool AlignFirst(const Candidate& a, const Candidate& b) {
  if (a.other_component != b.other_component) return a.other_component;
  if (a.similarity.has_value() != b.similarity.has_value()) return a.similarity.has_value();
  if (a.similarity && *a.similarity != *b.similarity) return *a.similarity > *b.similarity;
  return a.submap.uploaded_unix_ms > b.submap.uploaded_unix_ms;
}

}  // namespace

CandidateSelection SelectCandidates(const GraphModel& graph, const storage::SubmapRecord& submap,
                                    const alignment::MapSignature& signature,
                                    const SignatureLookup& signature_of, size_t max_candidates) {
  const GraphModel::Node* own = graph.FindNode(submap.submap_id);
  const std::string own_component = own != nullptr ? own->component_id : submap.submap_id;
  CandidateSelection selection;
  std::vector<Candidate> all;
  for (const GraphModel::Node& node : graph.nodes) {
    if (node.submap.submap_id == submap.submap_id) continue;
    ++selection.considered;
    if (!ResolutionsCompatible(node.submap.resolution, submap.resolution)) {
      ++selection.skipped_resolution;
      continue;
    }
    Candidate candidate;
    candidate.submap = node.submap;
    candidate.other_component = node.component_id != own_component;
    if (auto other = signature_of(node.submap)) {
      candidate.similarity = alignment::SignatureSimilarity(signature, *other);
    }
    all.push_back(std::move(candidate));
  }
  std::stable_sort(all.begin(), all.end(), AlignFirst);
  if (all.size() > max_candidates) all.resize(max_candidates);
  selection.chosen = std::move(all);
  return selection;
}

}  // namespace atlas::server
