// How much the atlas trusts one edge, for choosing which edges place the submaps: the poses
// follow a maximum spanning tree over this quality, so where edges disagree around a cycle the
// better ones win.
//
// Ranking, first by tier (a higher tier always wins), then by verification score, then by the
// strength of the information matrix:
//   kAdmin       pinned edges and manual links: an admin's word is taken over any estimate;
//   kValidated   accepted edges found or refined by alignment and passed verification;
//   kGiven       accepted pose hints (relative / odometry) not yet refined;
//   kUnverified  hint edges whose refinement did not validate: used only when nothing better
//                joins the two sides.
// Rejected and superseded edges are not usable (storage::IsUsable) and have no quality.
//
// Thread safety: value types and free functions; thread-safe.
#pragma once

#include "atlas/server/hint_edges.h"  // the method names, kManualMethod among them
#include "atlas/storage/records.h"

namespace atlas::server {

// The score key under which an alignment edge stores AlignResult::verification_score.
inline constexpr char kVerificationScoreKey[] = "verification_score";
// The occupancy verifier's score is the model's plus the scene's overlap share (each in [0, 1])
// minus a conflict penalty, so a perfect match scores 2.
inline constexpr double kMaxVerificationScore = 2.0;

enum class EdgeTier : int { kUnverified = 1, kGiven = 2, kValidated = 3, kAdmin = 4 };

struct EdgeQuality {
  EdgeTier tier = EdgeTier::kUnverified;
  // The edge's verification score clamped to [0, kMaxVerificationScore]; 0 when absent.
  double verification = 0.0;
  // Smallest eigenvalue of the translational 3x3 block of the information matrix (1/m^2): the
  // edge's weakest direction; 0 when unknown.
  double information = 0.0;
};

// Lexicographic over (tier, verification, information).
bool operator<(const EdgeQuality& a, const EdgeQuality& b);

// The quality of a usable edge (the status is only read to tell unverified from accepted).
EdgeQuality QualityOf(const storage::EdgeRecord& edge);

}  // namespace atlas::server
