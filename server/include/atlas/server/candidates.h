// Which stored submaps an upload of unknown pose is aligned against, and in which order:
// submaps of other components first (a match there joins two components; one in the submap's
// own component only closes a cycle), then by signature similarity (highest first; a candidate
// whose signature is not known yet comes after the known ones, newest upload first), capped at
// max_candidates. Pairs whose resolutions differ by more than kMaxResolutionRatio are skipped:
// the aligner cannot match structure seen at such different scales. A pair an admin rejected an
// edge of is skipped too, so a search never brings back a match that was judged wrong.
//
// Thread safety: free function on values; thread-safe.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "atlas/alignment/aligner.h"
#include "atlas/server/graph_model.h"
#include "atlas/storage/records.h"

namespace atlas::server {

inline constexpr double kMaxResolutionRatio = 4.0;

struct Candidate {
  storage::SubmapRecord submap;
  bool other_component = true;
  std::optional<double> similarity;  // SignatureSimilarity, when the signature is known
};

struct CandidateSelection {
  std::vector<Candidate> chosen;  // in the order to align
  size_t considered = 0;          // submaps other than the new one
  size_t skipped_resolution = 0;  // left out for their resolution ratio
  size_t skipped_rejected = 0;    // left out: an edge between the pair was rejected
};

using SignatureLookup =
    std::function<std::optional<alignment::MapSignature>(const storage::SubmapRecord&)>;

CandidateSelection SelectCandidates(const GraphModel& graph, const storage::SubmapRecord& submap,
                                    const alignment::MapSignature& signature,
                                    const SignatureLookup& signature_of, size_t max_candidates);

}  // namespace atlas::server
