#include "atlas/server/candidates.h"

#include <algorithm>
#include <set>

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

// Submaps that share a rejected edge with `submap_id`, in either direction.
std::set<std::string> RejectedPartners(const GraphModel& graph, const std::string& submap_id) {
  std::set<std::string> partners;
  for (const storage::EdgeRecord& edge : graph.edges) {
    if (edge.status != storage::EdgeStatus::kRejected) continue;
    if (edge.from_submap_id == submap_id) partners.insert(edge.to_submap_id);
    if (edge.to_submap_id == submap_id) partners.insert(edge.from_submap_id);
  }
  return partners;
}

}  // namespace

CandidateSelection SelectCandidates(const GraphModel& graph, const storage::SubmapRecord& submap,
                                    const alignment::MapSignature& signature,
                                    const SignatureLookup& signature_of, size_t max_candidates) {
  const GraphModel::Node* own = graph.FindNode(submap.submap_id);
  const std::string own_component = own != nullptr ? own->component_id : submap.submap_id;
  const std::set<std::string> rejected = RejectedPartners(graph, submap.submap_id);
  CandidateSelection selection;
  std::vector<Candidate> all;
  for (const GraphModel::Node& node : graph.nodes) {
    if (node.submap.submap_id == submap.submap_id) continue;
    ++selection.considered;
    if (rejected.count(node.submap.submap_id) > 0) {
      ++selection.skipped_rejected;
      continue;
    }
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
