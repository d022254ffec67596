// Copying a whole atlas from one database to another (SQLite file to PostgreSQL, or back), then
// verifying the copy: the same robots, submap versions (records and blob SHA-256), edges, anchor
// pins, optimised poses and active jobs. Used by `atlasd migrate`.
//
// What the copy keeps and what it renumbers: submap ids and versions, upload times, edge ends,
// transforms, scores, statuses, pins and creation times are kept; edge ids are assigned anew in
// the same order (superseded_by and the suspects of the pose set follow them); the pose set
// becomes version 1; anchor pins keep their order (their pin times become the copy's); queued
// and running jobs are queued again for their submaps; finished jobs are history and stay
// behind.
//
// Thread safety: stateless functions; each database is used from the calling thread only.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "atlas/storage/atlas_db.h"

namespace atlas::server {

struct AtlasCopyReport {
  uint64_t robots = 0;
  uint64_t submaps = 0;
  uint64_t versions = 0;
  uint64_t blob_bytes = 0;
  uint64_t edges = 0;
  uint64_t anchor_pins = 0;
  uint64_t poses = 0;                   // in the copied pose set
  uint64_t jobs_requeued = 0;           // active jobs queued again in the copy
  uint64_t jobs_left_behind = 0;        // finished jobs (history) not copied
  std::map<int64_t, int64_t> edge_ids;  // source edge id -> copy's edge id
};

// Copies `source` into `dest`, which must hold no submap (FAILED_PRECONDITION otherwise).
// FAILED_PRECONDITION as well for a submap whose versions do not run from 1 (an id deleted and
// uploaded again): the copy would renumber them. On error `dest` holds a partial copy: start
// again on an empty database.
absl::StatusOr<AtlasCopyReport> CopyAtlas(storage::AtlasDb& source, storage::AtlasDb& dest);

// Reads both databases again and compares them: counts, every version's record and the SHA-256
// of its blob, every edge (through `edge_ids`), the pins' order and the pose set. DATA_LOSS
// naming the first difference.
absl::Status VerifyAtlasCopy(storage::AtlasDb& source, storage::AtlasDb& dest,
                             const std::map<int64_t, int64_t>& edge_ids);

}  // namespace atlas::server
