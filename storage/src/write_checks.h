// Checks and messages shared by both backends' writes, so that SQLite and PostgreSQL refuse the
// same inputs with the same codes and words: the checks run before a write unit begins, the
// messages name what a write found stored.
//
// Thread safety: stateless functions; safe from any thread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "atlas/storage/atlas_db.h"
#include "atlas/storage/records.h"

namespace atlas::storage::internal {

// "insert edge 'a' -> 'b'": names an edge insert in messages.
std::string InsertName(const EdgeRecord& edge);
// "commit edges: set status of edge N".
std::string StatusChangeName(int64_t edge_id);

// An edge to insert: its fields, and no replacement named for a status that takes none.
absl::Status ValidateNewEdge(const EdgeRecord& edge);
// A status change of `what`: known status, valid superseded_by for it.
absl::Status ValidateStatusChange(std::string_view what, EdgeStatus status, int64_t edge_id,
                                  int64_t superseded_by);
// Every insert and status change of a commit (superseded_by_insert indexes into the inserts).
absl::Status ValidateCommit(const AtlasDb::EdgeCommit& commit);
// Ids, a version and finite values in every pose and suspect.
absl::Status ValidatePoseSet(const PoseSet& set);
// A known kind for a job of `what`.
absl::Status ValidateJobKind(std::string_view what, JobKind kind);
// A known state for an update of job `job_id`.
absl::Status ValidateJobState(uint64_t job_id, JobState state);

// NOT_FOUND for an edge end: the submap (version 0: any version) is not stored.
absl::Status EdgeEndNotFound(std::string_view what, std::string_view submap_id, uint32_t version);
// NOT_FOUND naming the edge.
absl::Status EdgeNotFoundError(std::string_view what, int64_t edge_id);
// ABORTED: `submap_id` is at `latest` (0: deleted), not at the `expected` version a job saw.
absl::Status StaleVersionError(std::string_view submap_id, uint32_t latest, uint32_t expected);
// ALREADY_EXISTS: the submap id belongs to `owner`, not to the uploading robot.
absl::Status ForeignSubmapError(const SubmapRecord& submap, std::string_view owner);
// FAILED_PRECONDITION: the database's schema version `found` is newer than this build's.
absl::Status NewerSchemaError(int found);
// NOT_FOUND: submap `submap_id` (version 0: any version) is not stored.
absl::Status SubmapVersionNotFound(std::string_view submap_id, uint32_t version);
// NOT_FOUND for a call on a submap id that has no stored version; `what` names the call.
absl::Status SubmapIdNotFound(std::string_view what, std::string_view submap_id);

}  // namespace atlas::storage::internal
