// The schema scripts of the atlas database, one per schema version, applied in order by
// MigrateSchema (schema.h). Tests run the early ones by hand to build old databases.
//
// Thread safety: constant data; safe from any thread.
#pragma once

namespace atlas::storage::internal {

struct Migration {
  int to_version;   // the user_version the database has after this step
  const char* sql;  // fixed script; it ends by setting PRAGMA user_version = to_version
};

// Append new steps at the end; never edit a released one (databases in the field ran it).
//
// Conventions: STRICT tables (a wrong type is an error, not silently stored); times are Unix
// milliseconds; enums are the integer values of the records.h enums; a 4x4 transform is a
// 128-byte BLOB of 16 IEEE-754 doubles, little-endian, row-major (see codec.h); a score is kept
// as the 64-bit pattern of its double because a REAL column turns -0.0 into 0 and NaN into NULL.
// Octree blobs live in their own table so that listing submaps never pages them in. edges and
// jobs use AUTOINCREMENT so an id handed to a client is never reused after a delete.
inline constexpr Migration kMigrations[] = {
    {1, R"sql(
CREATE TABLE robots (
  robot_id      TEXT PRIMARY KEY NOT NULL CHECK (length(robot_id) > 0),
  first_seen_ms INTEGER NOT NULL
) STRICT;

CREATE TABLE submaps (
  submap_id         TEXT NOT NULL CHECK (length(submap_id) > 0),
  version           INTEGER NOT NULL CHECK (version >= 1),
  robot_id          TEXT NOT NULL REFERENCES robots (robot_id),
  format            INTEGER NOT NULL CHECK (format IN (1, 2)),
  resolution        REAL NOT NULL CHECK (resolution > 0),
  node_count        INTEGER NOT NULL CHECK (node_count >= 0),
  byte_size         INTEGER NOT NULL CHECK (byte_size >= 0),
  bbox_min_x        REAL NOT NULL,
  bbox_min_y        REAL NOT NULL,
  bbox_min_z        REAL NOT NULL,
  bbox_max_x        REAL NOT NULL,
  bbox_max_y        REAL NOT NULL,
  bbox_max_z        REAL NOT NULL,
  uploaded_ms       INTEGER NOT NULL,
  hint_kind         INTEGER NOT NULL CHECK (hint_kind IN (0, 1, 2)),
  hint_reference_id TEXT NOT NULL,
  hint_transform    BLOB NOT NULL CHECK (length(hint_transform) = 128),
  PRIMARY KEY (submap_id, version)
) STRICT;
CREATE INDEX submaps_by_robot ON submaps (robot_id);

CREATE TABLE submap_blobs (
  submap_id TEXT NOT NULL,
  version   INTEGER NOT NULL,
  blob      BLOB NOT NULL,
  PRIMARY KEY (submap_id, version),
  FOREIGN KEY (submap_id, version) REFERENCES submaps (submap_id, version)
) STRICT;

CREATE TABLE edges (
  edge_id        INTEGER PRIMARY KEY AUTOINCREMENT,
  from_submap_id TEXT NOT NULL CHECK (length(from_submap_id) > 0),
  to_submap_id   TEXT NOT NULL CHECK (length(to_submap_id) > 0),
  transform      BLOB NOT NULL CHECK (length(transform) = 128),
  method         TEXT NOT NULL,
  status         INTEGER NOT NULL CHECK (status IN (1, 2)),
  created_ms     INTEGER NOT NULL,
  CHECK (from_submap_id <> to_submap_id)
) STRICT;
CREATE INDEX edges_by_from ON edges (from_submap_id);
CREATE INDEX edges_by_to ON edges (to_submap_id);

CREATE TABLE edge_scores (
  edge_id    INTEGER NOT NULL REFERENCES edges (edge_id) ON DELETE CASCADE,
  name       TEXT NOT NULL,
  value_bits INTEGER NOT NULL,
  PRIMARY KEY (edge_id, name)
) STRICT, WITHOUT ROWID;

CREATE TABLE jobs (
  job_id     INTEGER PRIMARY KEY AUTOINCREMENT,
  submap_id  TEXT NOT NULL,
  version    INTEGER NOT NULL,
  state      INTEGER NOT NULL CHECK (state IN (1, 2, 3, 4)),
  stage      TEXT NOT NULL,
  reason     TEXT NOT NULL,
  created_ms INTEGER NOT NULL,
  updated_ms INTEGER NOT NULL,
  FOREIGN KEY (submap_id, version) REFERENCES submaps (submap_id, version)
) STRICT;
CREATE INDEX jobs_by_submap ON jobs (submap_id, version);
CREATE INDEX jobs_by_state ON jobs (state);

PRAGMA user_version = 1;
)sql"},
    // Edges gain the versions of their ends, an information matrix (a 288-byte BLOB of 36
    // doubles, encoded as the 4x4 transforms are), the statuses superseded and unverified, an
    // admin's pin and the id of the edge that superseded them. SQLite cannot alter a CHECK, so
    // the table is rebuilt under the same edge ids; MigrateSchema runs this with foreign keys
    // off, else dropping the old table would cascade into edge_scores. The AUTOINCREMENT
    // counter moves over with the table, so ids of edges deleted before stay unused. Existing
    // edges relate the latest versions of their ends.
    // Jobs gain their kind (existing ones were all uploads). anchor_pins keeps the admins'
    // anchors; pin_id orders the pins. submap_last_versions remembers the highest version ever
    // stored per submap id, so an id uploaded again after a delete continues its numbering.
    {2, R"sql(
CREATE TABLE edges_v2 (
  edge_id        INTEGER PRIMARY KEY AUTOINCREMENT,
  from_submap_id TEXT NOT NULL CHECK (length(from_submap_id) > 0),
  from_version   INTEGER NOT NULL CHECK (from_version >= 1),
  to_submap_id   TEXT NOT NULL CHECK (length(to_submap_id) > 0),
  to_version     INTEGER NOT NULL CHECK (to_version >= 1),
  transform      BLOB NOT NULL CHECK (length(transform) = 128),
  information    BLOB NOT NULL CHECK (length(information) = 288),
  method         TEXT NOT NULL,
  status         INTEGER NOT NULL CHECK (status IN (1, 2, 3, 4)),
  pinned         INTEGER NOT NULL CHECK (pinned IN (0, 1)),
  superseded_by  INTEGER NOT NULL CHECK (superseded_by >= 0),
  created_ms     INTEGER NOT NULL,
  CHECK (from_submap_id <> to_submap_id)
) STRICT;
INSERT INTO edges_v2 (edge_id, from_submap_id, from_version, to_submap_id, to_version,
                      transform, information, method, status, pinned, superseded_by, created_ms)
  SELECT e.edge_id, e.from_submap_id,
         COALESCE((SELECT MAX(version) FROM submaps WHERE submap_id = e.from_submap_id), 1),
         e.to_submap_id,
         COALESCE((SELECT MAX(version) FROM submaps WHERE submap_id = e.to_submap_id), 1),
         e.transform, zeroblob(288), e.method, e.status, 0, 0, e.created_ms
  FROM edges AS e;
DELETE FROM sqlite_sequence WHERE name = 'edges_v2';
INSERT INTO sqlite_sequence (name, seq) SELECT 'edges_v2', seq FROM sqlite_sequence
  WHERE name = 'edges';
DROP TABLE edges;
ALTER TABLE edges_v2 RENAME TO edges;
CREATE INDEX edges_by_from ON edges (from_submap_id);
CREATE INDEX edges_by_to ON edges (to_submap_id);

ALTER TABLE jobs ADD COLUMN kind INTEGER NOT NULL DEFAULT 1 CHECK (kind IN (1, 2));

CREATE TABLE anchor_pins (
  pin_id    INTEGER PRIMARY KEY AUTOINCREMENT,
  submap_id TEXT NOT NULL UNIQUE CHECK (length(submap_id) > 0),
  pinned_ms INTEGER NOT NULL
) STRICT;

CREATE TABLE submap_last_versions (
  submap_id    TEXT PRIMARY KEY NOT NULL CHECK (length(submap_id) > 0),
  last_version INTEGER NOT NULL CHECK (last_version >= 1)
) STRICT, WITHOUT ROWID;
INSERT INTO submap_last_versions (submap_id, last_version)
  SELECT submap_id, MAX(version) FROM submaps GROUP BY submap_id;

PRAGMA user_version = 2;
)sql"},
    {3, R"sql(
CREATE TABLE pose_sets (
  pose_version INTEGER PRIMARY KEY AUTOINCREMENT,
  created_ms   INTEGER NOT NULL
) STRICT;

CREATE TABLE pose_set_poses (
  pose_version   INTEGER NOT NULL REFERENCES pose_sets (pose_version) ON DELETE CASCADE,
  submap_id      TEXT NOT NULL CHECK (length(submap_id) > 0),
  submap_version INTEGER NOT NULL CHECK (submap_version >= 1),
  component_id   TEXT NOT NULL CHECK (length(component_id) > 0),
  transform      BLOB NOT NULL CHECK (length(transform) = 128),
  inputs_hash    INTEGER NOT NULL,
  PRIMARY KEY (pose_version, submap_id)
) STRICT, WITHOUT ROWID;

CREATE TABLE pose_set_suspects (
  pose_version       INTEGER NOT NULL REFERENCES pose_sets (pose_version) ON DELETE CASCADE,
  edge_id            INTEGER NOT NULL,
  rotation_deg_bits  INTEGER NOT NULL,
  translation_m_bits INTEGER NOT NULL,
  PRIMARY KEY (pose_version, edge_id)
) STRICT, WITHOUT ROWID;

PRAGMA user_version = 3;
)sql"},
    // Several atlasd nodes share a PostgreSQL atlas (its version 4 adds the same tables and
    // columns). An SQLite file is served by one atlasd: nodes stays empty and jobs are never
    // leased, but the columns exist so an atlas copies between backends as it is.
    {4, R"sql(
CREATE TABLE nodes (
  node_id      TEXT PRIMARY KEY NOT NULL CHECK (length(node_id) > 0),
  host         TEXT NOT NULL,
  pid          INTEGER NOT NULL,
  address      TEXT NOT NULL,
  started_ms   INTEGER NOT NULL,
  heartbeat_ms INTEGER NOT NULL
) STRICT;

ALTER TABLE jobs ADD COLUMN owner_node TEXT NOT NULL DEFAULT '';
ALTER TABLE jobs ADD COLUMN lease_expiry_ms INTEGER NOT NULL DEFAULT 0;

PRAGMA user_version = 4;
)sql"},
};

}  // namespace atlas::storage::internal
