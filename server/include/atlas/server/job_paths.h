// The ways a job links its submap into the atlas. Each path adds to a PathOutcome what the job
// will commit (edges to insert, remove or re-status, and every version it aligned against)
// without writing anything itself; the runner commits the outcome in one step, so a job that
// fails or is cancelled leaves the atlas as it was. A path returns CANCELLED when the server's
// shutdown interrupted an alignment.
//
// Edge direction: an alignment of scene `from` against model `to` gives T_from_to =
// T_scene_model; the job's own submap is the model.
//
// Thread safety: free functions run by the job's worker thread.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "atlas/server/job_context.h"
#include "atlas/storage/atlas_db.h"

namespace atlas::server {

struct PathOutcome {
  storage::AtlasDb::EdgeCommit commit;
  std::vector<std::string> summary;  // one phrase per path taken, joined into the job's reason
  size_t validated = 0;              // validated edges among commit.insert
};

// Records that the outcome depends on `submap` still being its id's latest version.
void ExpectLatest(const storage::SubmapRecord& submap, PathOutcome& outcome);

// Full search: aligns the job's submap against the candidates SelectCandidates picks, each pair
// a job stage ("align 3/7 against kitchen-2"); every validated match becomes an edge.
absl::Status FullSearch(JobContext& context, PathOutcome& outcome);

// Refine() of model `to` against scene `from` from T_guess_from_to, one of them the job's own
// submap (its prepared map is reused); the other is prepared through the cache. CANCELLED when
// the server stopped it.
absl::StatusOr<alignment::AlignResult> RefinePair(JobContext& context,
                                                  const storage::SubmapRecord& from,
                                                  const storage::SubmapRecord& to,
                                                  const Eigen::Matrix4d& T_guess_from_to);

// Refinement of the edge a robot's pose hint gave (stored by StoreGivenEdge), stage "refine
// given pose against R": when the refined pose validates it becomes an edge of method
// "refine:<method>" and the given edge is set superseded by it; otherwise the given edge is set
// unverified (still used, flagged).
absl::Status RefineGivenEdge(JobContext& context, const storage::EdgeRecord& given,
                             PathOutcome& outcome);

// A robot's later submap without a hint edge (unknown pose, or odometry whose predecessor had
// none): once one of the robot's submaps is linked into a component, the newest such submap P
// is the reference, stage "refine from P". The robot's submaps are taken to share its map frame:
// the guess is inv(T_robot_P) * T_robot_new, each the odometry pose when given, else identity. True
// when the refined pose validated (an edge "refine:<method>" is added); false when the caller
// should fall back to the full search.
absl::StatusOr<bool> RefineFromRobotsPrevious(JobContext& context, PathOutcome& outcome);

// A new version: every usable, non-pinned edge of an older version is refined from its old
// transform against the new version (stage "revalidate 2/3 against X"). One that validates is
// written again for the new version ("refine:<method>"); a given edge that does not is kept as
// unverified, an alignment edge that does not is dropped. Edges to `skip_other_end` (the
// reference a new hint links to, refined on its own) are left to that path.
absl::Status RevalidateOlderVersionEdges(JobContext& context, const std::string& skip_other_end,
                                         PathOutcome& outcome);

// Makes a job run again (after a crash) replace what its first run wrote instead of adding to
// it: removes the stored edges that join the same versions, in the same direction and with the
// same method, as an edge the outcome inserts (pinned and rejected ones stay).
void ReplaceRepeatedEdges(JobContext& context, PathOutcome& outcome);

// Removes the edges of older versions of the job's submap that a new version replaces: every
// non-pinned edge that is not rejected and names an older version of the submap at its end.
void RemoveOlderVersionEdges(JobContext& context, PathOutcome& outcome);

// For a realign: removes the submap's own non-pinned alignment edges (not given ones, not
// rejected ones, not a refinement that stands for a given edge it superseded).
void RemoveAlignmentEdges(JobContext& context, PathOutcome& outcome);

}  // namespace atlas::server
