// The edges a job writes: built from an alignment result (transform, information, method,
// scores, both versions), and written in the one serialised commit step that re-checks the
// versions the job aligned against and then publishes the new graph.
//
// Thread safety: free functions; thread-safe (the commit runs under the database lock).
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/alignment/aligner.h"
#include "atlas/server/job_context.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/storage/records.h"

namespace atlas::server {

// An edge from -> to for a result whose scene was `from` and model `to`; status accepted.
// Scores: the pipeline's own, plus verification_score, overlap, runner_up_score and seconds.
storage::EdgeRecord EdgeFromResult(const alignment::AlignResult& result,
                                   const storage::SubmapRecord& from,
                                   const storage::SubmapRecord& to, const std::string& method);

// True when both edges join the same versions of the same submaps in the same direction.
bool SameEnds(const storage::EdgeRecord& a, const storage::EdgeRecord& b);

// "no_overlap: <the aligner's sentence>" for a refused result.
std::string RefusalText(const alignment::AlignResult& result);

// CommitEdges, then AtlasView::Refresh, both under the database lock, so every reader sees the
// graph either before or after the whole commit. ABORTED when a version in expect_latest
// changed meanwhile (nothing written). A failed refresh after a commit is logged: the next
// write refreshes again.
absl::StatusOr<std::vector<storage::EdgeRecord>> CommitAndPublish(
    JobServices& services, const storage::AtlasDb::EdgeCommit& commit);

}  // namespace atlas::server
