// The atlas database: robots, submap versions with their octree blobs, edges, jobs, anchor pins
// and optimised poses, behind one interface with two backends:
//   - an SQLite file in WAL mode (the default; ":memory:" for tests), versioned with PRAGMA
//     user_version;
//   - a PostgreSQL database (Params::path a "postgresql://USER@HOST:PORT/DBNAME" URL, through
//     libpq), versioned in its atlas_schema table, so several atlasd nodes can share one atlas.
// Both migrate the schema on Open() and answer every call with the same records and the same
// absl::Status codes.
//
// Thread safety: NOT thread-safe. An AtlasDb owns one connection; use each instance from one
// thread at a time (the server serialises access or opens one instance per thread). Several
// instances may open the same database: SQLite's WAL lets readers run beside one writer;
// PostgreSQL serialises the writers of all instances (of all nodes) on one advisory lock.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/storage/records.h"

namespace atlas::storage {

class AtlasDb {
 public:
  struct Params {
    // An SQLite file (":memory:" for tests), or a PostgreSQL URL
    // "postgresql://USER@HOST:PORT/DBNAME" (IsPostgresUrl). A URL must not carry a password:
    // libpq takes it from PGPASSWORD or the password file, TLS settings from the PG* variables.
    std::string path;
    int busy_timeout_ms = 5000;  // how long a statement waits for a lock held by another connection
    // PostgreSQL: how this connection holds the atlas for as long as it lives. kShared: an
    // atlasd node (several nodes serve one atlas); kExclusive: alone (the source of a migrate),
    // so it fails with FAILED_PRECONDITION while a node serves the atlas, and a node fails to
    // start while it is held. Other connections (tools, tests) read and write either way. An
    // SQLite file is guarded by the server's own lock file instead; this does nothing there.
    enum class Serving { kNone, kShared, kExclusive };
    Serving serving = Serving::kNone;
    // PostgreSQL, a connection of an atlasd node: the node it works for. Jobs it queues are
    // leased to the node until now + job_lease_ms; UpdateJob and a CommitEdges naming a job
    // succeed only while the node holds that job's lease (and extend it). Empty: no leases.
    // SQLite refuses a node id (INVALID_ARGUMENT): one atlasd serves a file.
    std::string node_id = {};
    int64_t job_lease_ms = 30000;  // how long a lease lasts unless renewed, ms
  };

  // Opens (creating if needed) the database and migrates the schema to the current version.
  // SQLite: enables WAL and foreign keys. PostgreSQL: connects (the database must exist) and
  // creates the tables on first use. Fails with a status naming the problem (unreadable file,
  // unreachable server, a password in the URL, a schema newer than this build, ...).
  static absl::StatusOr<std::unique_ptr<AtlasDb>> Open(const Params& params);
  // True when `path` names a PostgreSQL database ("postgresql://" or "postgres://").
  static bool IsPostgresUrl(std::string_view path);
  // Checks a path without opening it: INVALID_ARGUMENT for a PostgreSQL URL that does not parse
  // or carries a password (the message does not repeat the URL). Open() runs the same check.
  static absl::Status CheckPath(std::string_view path);
  virtual ~AtlasDb() = default;
  AtlasDb(const AtlasDb&) = delete;
  AtlasDb& operator=(const AtlasDb&) = delete;

  // The schema version this build creates and reads (PRAGMA user_version in SQLite).
  static constexpr int kSchemaVersion = 4;
  // The open database's user_version (kSchemaVersion after a successful Open; -1 when it
  // cannot be read).
  virtual int SchemaVersion() const = 0;

  // Stores a new version of `submap` (its version field is ignored and assigned: the highest
  // version the id ever had, deleted ones included, + 1) with its blob, registers the robot,
  // and when `queue_job` is true queues an upload job for it, all in one transaction. Returns
  // the stored record and the job (job_id 0 when none was queued). byte_size is set to blob.size();
  // uploaded_unix_ms 0 means now. INVALID_ARGUMENT for an empty id, a resolution <= 0, a non-finite
  // box or transform, an unknown enum, or a relative hint without reference; ALREADY_EXISTS when
  // the submap id belongs to another robot (ids are chosen by robots and must not collide).
  struct Inserted {
    SubmapRecord submap;
    JobRecord job;
  };
  virtual absl::StatusOr<Inserted> InsertSubmapVersion(const SubmapRecord& submap,
                                                       std::string_view blob, bool queue_job) = 0;

  // Latest version when version == 0. NOT_FOUND for an unknown id or version.
  virtual absl::StatusOr<SubmapRecord> GetSubmap(std::string_view submap_id,
                                                 uint32_t version = 0) = 0;
  virtual absl::StatusOr<std::string> GetSubmapBlob(std::string_view submap_id,
                                                    uint32_t version = 0) = 0;
  // Bytes of every stored octree blob: all versions of every submap, as stored.
  virtual absl::StatusOr<uint64_t> StoredBlobBytes() = 0;
  // Latest version of every submap (optionally of one robot), ordered by first upload time.
  virtual absl::StatusOr<std::vector<SubmapRecord>> ListLatestSubmaps(
      std::string_view robot_id = {}) = 0;

  // Deletes every version of the submap, its blobs, its edges, its jobs and its anchor pin in
  // one transaction. NOT_FOUND for an unknown id. The robot stays registered. Version numbers
  // of a deleted id are never handed out again: uploading the id later continues after the last
  // version it had, so nothing that named an old version can mistake the new map for it.
  // `relink`, when given, runs inside the same transaction after the delete (for edges that
  // follow from it, e.g. the odometry successor joining its predecessor's predecessor); its
  // error rolls the whole delete back.
  struct Deleted {
    uint32_t versions = 0;
    uint32_t edges = 0;
  };
  virtual absl::StatusOr<Deleted> DeleteSubmap(
      std::string_view submap_id, const std::function<absl::Status(AtlasDb&)>& relink = {}) = 0;

  // Both ends must exist (NOT_FOUND otherwise) and differ (INVALID_ARGUMENT). Returns the
  // stored edge with its id; a version of 0 is stored as that end's latest version;
  // created_unix_ms 0 means now. Scores and information round-trip bit-exactly.
  virtual absl::StatusOr<EdgeRecord> InsertEdge(const EdgeRecord& edge) = 0;
  // NOT_FOUND naming the id.
  virtual absl::StatusOr<EdgeRecord> GetEdge(int64_t edge_id) = 0;
  // Every edge, by edge_id (= creation order).
  virtual absl::StatusOr<std::vector<EdgeRecord>> ListEdges() = 0;
  // The edges with `submap_id` at either end, by edge_id.
  virtual absl::StatusOr<std::vector<EdgeRecord>> ListEdgesOf(std::string_view submap_id) = 0;
  // Sets an edge's status and superseded_by: a kSuperseded edge names the existing edge that
  // replaced it, any other status passes 0 (INVALID_ARGUMENT otherwise). NOT_FOUND naming the
  // edge (or the replacement) when it is not stored.
  virtual absl::Status SetEdgeStatus(int64_t edge_id, EdgeStatus status,
                                     int64_t superseded_by = 0) = 0;
  // NOT_FOUND naming the id.
  virtual absl::Status SetEdgePinned(int64_t edge_id, bool pinned) = 0;
  // In one unit: removes the edges touching `submap_id` whose method starts with any of
  // `method_prefixes`, then inserts `edges` (as InsertEdge does; on any error nothing changes).
  // Used to re-derive hint edges so that a crash never leaves them half done.
  virtual absl::StatusOr<std::vector<EdgeRecord>> ReplaceEdgesOf(
      std::string_view submap_id, const std::vector<std::string>& method_prefixes,
      const std::vector<EdgeRecord>& edges) = 0;

  // The one serialised write of an alignment job's outcome, in one transaction:
  //   1. every (submap id, version) in `expect_latest` must still be that submap's latest
  //      version, else ABORTED naming the first that changed (the caller aligned against a
  //      stale map: nothing is written, it may retry);
  //   2. the edges in `remove` are deleted (NOT_FOUND if one is gone);
  //   3. `status_changes` are applied (edge id -> status; superseded_by of a kSuperseded change
  //      is the id of the insert at index `superseded_by_insert`, or else the given
  //      `superseded_by`, an existing edge's id; other statuses name no replacement);
  //   4. `insert` is inserted (both ends must exist).
  // Returns the inserted edges with their ids, in order. INVALID_ARGUMENT (before anything is
  // read) for an invalid insert or status change.
  struct EdgeCommit {
    std::vector<std::pair<std::string, uint32_t>> expect_latest;
    std::vector<int64_t> remove;
    struct StatusChange {
      int64_t edge_id = 0;
      EdgeStatus status = EdgeStatus::kAccepted;
      int superseded_by_insert = -1;  // index into `insert`, or -1
      int64_t superseded_by = 0;      // an existing edge, when superseded_by_insert is -1
    };
    std::vector<StatusChange> status_changes;
    std::vector<EdgeRecord> insert;
    // When not 0: that job is set done (stage "done", reason job_reason) in the same
    // transaction, and on a node's connection only while the node holds its lease, else
    // FAILED_PRECONDITION "lease lost" and nothing is written, so a job taken over by another
    // node never commits twice.
    uint64_t job_id = 0;
    std::string job_reason;
  };
  virtual absl::StatusOr<std::vector<EdgeRecord>> CommitEdges(const EdgeCommit& commit) = 0;

  // Anchors pinned by an admin: the pinned submap becomes its component's anchor. When one
  // component holds several pinned submaps (after a merge), the latest pin wins. PinAnchor on an
  // unknown id is NOT_FOUND. Deleting a submap removes its pin.
  virtual absl::Status PinAnchor(std::string_view submap_id) = 0;
  struct AnchorPin {
    std::string submap_id;
    int64_t pinned_unix_ms = 0;
  };
  // By pin time, oldest first.
  virtual absl::StatusOr<std::vector<AnchorPin>> ListAnchorPins() = 0;

  // The pose-graph optimisation's output. StorePoseSet writes a whole set in one transaction,
  // assigns it the next pose_version (returned) and drops the older sets, so a reader always
  // gets one consistent set. INVALID_ARGUMENT for an empty id, version 0 or a non-finite value.
  virtual absl::StatusOr<int64_t> StorePoseSet(const PoseSet& set) = 0;
  // The newest set; pose_version 0 (and nothing in it) when none was stored.
  virtual absl::StatusOr<PoseSet> NewestPoseSet() = 0;

  // Queues a job of `kind` for the submap's latest version (NOT_FOUND for an unknown id,
  // INVALID_ARGUMENT for an unknown kind).
  virtual absl::StatusOr<JobRecord> InsertJob(std::string_view submap_id, JobKind kind) = 0;

  // NOT_FOUND naming the id.
  virtual absl::StatusOr<JobRecord> GetJob(uint64_t job_id) = 0;
  // By job_id (= creation order); active = queued or running.
  virtual absl::StatusOr<std::vector<JobRecord>> ListJobs(bool active_only) = 0;
  // Jobs left queued or running (e.g. by a crash), oldest first; running ones are set back to
  // queued in the same transaction so they run again.
  virtual absl::StatusOr<std::vector<JobRecord>> RequeueUnfinishedJobs() = 0;
  // Sets state, stage and reason, and updated_unix_ms to now. NOT_FOUND naming the id. On a
  // node's connection (Params::node_id) only while the node holds the job's lease, which it
  // extends; FAILED_PRECONDITION naming the holder otherwise.
  virtual absl::Status UpdateJob(uint64_t job_id, JobState state, std::string_view stage,
                                 std::string_view reason) = 0;

  // An online copy of the whole database at `dest_path`, made with SQLite's backup API while
  // other connections go on reading and writing. The copy holds every transaction committed
  // before the call (and possibly later ones: it is one consistent snapshot). It is written to
  // `dest_path`.tmp, checked (PRAGMA quick_check) and renamed over `dest_path`, so a crash
  // leaves either the old file or the whole copy there, never a part. The copy is one
  // self-contained file (rollback journal; Open() turns it back to WAL), so restoring is: stop
  // the server, put the copy in place of the database file (removing its -wal and -shm), start.
  // INVALID_ARGUMENT for an empty path, bad params, or the database's own files as destination;
  // UNAVAILABLE when other connections kept the copy locked out; the file system's error
  // otherwise. On error `dest_path` is left as it was. A PostgreSQL atlas answers
  // FAILED_PRECONDITION: it is backed up with PostgreSQL's own tools (pg_dump, pg_basebackup).
  struct BackupParams {
    // Pages per copy step (SQLite pages are 4 KiB by default); -1 copies all in one step.
    // Small steps keep each read snapshot short, so the -wal file can be checkpointed meanwhile.
    int pages_per_step = 256;
    int pause_ms = 1;  // pause between steps (ms), and before retrying a step refused by a lock
    // A write by another connection restarts the copy from its first page; after this many
    // restarts the copy holds one read snapshot until it ends (WAL writers are not blocked, but
    // the -wal file cannot be checkpointed past it meanwhile).
    int max_restarts = 8;
    int max_busy_retries = 1000;  // steps refused by a lock before giving up (UNAVAILABLE)
  };
  struct BackupReport {
    uint64_t pages = 0;                       // pages in the copy
    uint64_t bytes = 0;                       // size of the copy's file
    int restarts = 0;                         // times other connections' writes restarted the copy
    bool finished_from_one_snapshot = false;  // max_restarts was reached
  };
  // Asked before every copy step. A status other than OK ends the backup at once: the result
  // has that status's code and a message saying the backup was cancelled (and after how many
  // pages), the unfinished copy is removed and `dest_path` is left as it was.
  using BackupStop = std::function<absl::Status()>;
  absl::StatusOr<BackupReport> Backup(const std::string& dest_path) {
    return Backup(dest_path, BackupParams{});
  }
  virtual absl::StatusOr<BackupReport> Backup(const std::string& dest_path,
                                              const BackupParams& params,
                                              const BackupStop& stop = {}) = 0;

  // Several atlasd nodes on one PostgreSQL atlas. Every call below needs a connection with
  // Params::node_id set (FAILED_PRECONDITION otherwise, and always on SQLite).
  //
  // Registers the node (host, pid, address, start time; the id is Params::node_id), heartbeat
  // now; a row of the same id is replaced.
  virtual absl::Status RegisterNode(const NodeRecord& node) = 0;
  // Every registered node, by start time. (Allowed on any connection.)
  virtual absl::StatusOr<std::vector<NodeRecord>> ListNodes() = 0;
  // The node's heartbeat, and the leases of its queued and running jobs extended to now +
  // job_lease_ms; returns how many leases it holds. Also removes the rows of nodes silent for
  // longer than `forget_after_ms`.
  virtual absl::StatusOr<uint32_t> RenewLeases(int64_t forget_after_ms) = 0;
  // Takes over at most `limit` queued or running jobs whose lease ran out (their node died or
  // stalled) or that no node holds, oldest first: claimed with SELECT ... FOR UPDATE SKIP
  // LOCKED, so two nodes never take the same job; each is set queued and leased to this node.
  virtual absl::StatusOr<std::vector<JobRecord>> TakeExpiredJobs(int limit) = 0;
  // Takes at most `limit` jobs that another node holds and that have waited queued (not
  // running) for at least `waited_ms`, oldest first, claimed as above: a node with idle workers
  // shares the queue of a busy one. Each stays queued, leased to this node; the node it came
  // from no longer holds it, so it cannot start it.
  virtual absl::StatusOr<std::vector<JobRecord>> TakeWaitingJobs(int limit, int64_t waited_ms) = 0;
  // A clean stop: this node's unfinished jobs are set queued with no holder, so other nodes
  // take them at once, and its node row is removed.
  virtual absl::Status LeaveCluster() = 0;
  // Jobs changed (inserted or updated) by any connection, each as (job id, the node holding it
  // then); waits up to `timeout_ms` for the first. The first call starts listening: only
  // changes committed after it are reported.
  struct JobChange {
    uint64_t job_id = 0;
    std::string owner_node;
  };
  virtual absl::StatusOr<std::vector<JobChange>> WaitJobChanges(int timeout_ms) = 0;
  // How many commits changed the graph (submaps, edges, anchor pins) and the pose sets: a node
  // whose published picture was read at other counts must read it again.
  struct ChangeCounts {
    int64_t graph = 0;
    int64_t poses = 0;
    bool operator==(const ChangeCounts& other) const {
      return graph == other.graph && poses == other.poses;
    }
  };
  virtual absl::StatusOr<ChangeCounts> ReadChangeCounts() = 0;

  struct Counts {
    uint64_t robots = 0;
    uint64_t submaps = 0;  // distinct submap ids
    uint64_t versions = 0;
    uint64_t edges = 0;
    uint64_t jobs_active = 0;  // jobs_queued + jobs_running
    uint64_t jobs_queued = 0;
    uint64_t jobs_running = 0;
  };
  // All counts from one snapshot of the database.
  virtual absl::StatusOr<Counts> CountAll() = 0;

 protected:
  AtlasDb() = default;
};

}  // namespace atlas::storage
