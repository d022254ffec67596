// Plain records stored in the atlas database. Value types, no behaviour; thread-compatible.
//
// Frames: T_a_b maps coordinates of frame b into frame a (p_a = T_a_b * p_b).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace atlas::storage {

// Thesis section 9.3.2: what the uploading robot knows about the submap's pose.
enum class PoseHintKind : int {
  kUnknown = 0,   // align against the atlas
  kRelative = 1,  // T_reference_submap given for a stored reference submap
  kOdometry = 2,  // T_odom_submap in the robot's own odometry frame
};

enum class OctreeFileFormat : int { kBt = 1, kOt = 2 };

struct AxisBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d max = Eigen::Vector3d::Zero();  // metres
};

// One stored version of a submap (the octree blob is stored beside it, fetched separately).
struct SubmapRecord {
  std::string submap_id;  // globally unique, chosen by the robot
  std::string robot_id;
  uint32_t version = 0;  // assigned by the database: 1, 2, ... per submap id
  OctreeFileFormat format = OctreeFileFormat::kBt;
  double resolution = 0.0;  // metres
  uint64_t node_count = 0;
  uint64_t byte_size = 0;        // size of the blob (set by the database from the blob stored)
  AxisBox bounding_box;          // known space, submap frame
  int64_t uploaded_unix_ms = 0;  // 0 on insert = the time of the insert
  PoseHintKind hint_kind = PoseHintKind::kUnknown;
  std::string hint_reference_id;  // kRelative only
  Eigen::Matrix4d hint_transform =
      Eigen::Matrix4d::Identity();  // T_reference_submap or T_odom_submap
};

// How an edge takes part in the graph.
//   accepted    validated (by alignment or refinement) or given by a hint and not yet refined:
//               joins components and places submaps;
//   rejected    kept for inspection only, never used again (an admin's reject, or a failed
//               hypothesis kept on purpose);
//   superseded  a given (hint) edge whose refinement validated: the refined edge, named by
//               superseded_by, replaces it; kept for history, not used;
//   unverified  a given (hint) edge whose refinement did not validate: still used (the robot's
//               word is all there is) but flagged in the graph.
enum class EdgeStatus : int { kAccepted = 1, kRejected = 2, kSuperseded = 3, kUnverified = 4 };

// True for the statuses that join components and place submaps.
inline bool IsUsable(EdgeStatus status) {
  return status == EdgeStatus::kAccepted || status == EdgeStatus::kUnverified;
}

using Information6d = Eigen::Matrix<double, 6, 6>;

// A rigid transform between the frames of two submaps: T_from_to maps to's coordinates into
// from's frame. The versions say which stored versions of the two ends the transform relates.
struct EdgeRecord {
  int64_t edge_id = 0;  // assigned by the database
  std::string from_submap_id;
  uint32_t from_version = 0;  // 0 on insert = the latest version of from_submap_id
  std::string to_submap_id;
  uint32_t to_version = 0;  // 0 on insert = the latest version of to_submap_id
  Eigen::Matrix4d T_from_to = Eigen::Matrix4d::Identity();
  // Inverse covariance over (rx, ry, rz [rad], tx, ty, tz [m]) of the to-frame pose in the
  // from-frame; zero when unknown.
  Information6d information = Information6d::Zero();
  std::string method;  // "relative", "odometry", "manual", or an alignment method's name
  std::map<std::string, double> scores;
  EdgeStatus status = EdgeStatus::kAccepted;
  bool pinned = false;          // protected from re-validation (set by an admin)
  int64_t superseded_by = 0;    // edge id that replaced this one (status superseded), else 0
  int64_t created_unix_ms = 0;  // 0 on insert = the time of the insert
};

// One submap's pose in its component's frame, as the pose-graph optimisation left it.
struct OptimisedPose {
  std::string submap_id;
  uint32_t submap_version = 0;
  std::string component_id;  // the component's anchor submap id
  Eigen::Matrix4d T_component_submap = Eigen::Matrix4d::Identity();
  // A fingerprint of what the component's optimisation read (the same for all its members), so
  // that a restart can tell whether the stored poses are still the graph's.
  int64_t inputs_hash = 0;
};

// An edge the optimisation left out because the graph's cycles disagree with it; its residual
// against the optimised poses: rotation in degrees, translation in metres at the to-submap's
// box centre.
struct SuspectEdge {
  int64_t edge_id = 0;
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};

// One consistent set of optimised poses for the whole atlas, written in one transaction;
// readers take the newest set. pose_version 0 = none stored yet.
struct PoseSet {
  int64_t pose_version = 0;     // assigned by the database: 1, 2, ...
  int64_t created_unix_ms = 0;  // 0 on insert = the time of the insert
  std::vector<OptimisedPose> poses;
  std::vector<SuspectEdge> suspects;
};

enum class JobState : int { kQueued = 1, kRunning = 2, kDone = 3, kFailed = 4 };

// Why a job was queued.
//   upload   a new version arrived: link it (hint, refinement, or full search);
//   realign  an admin asked for the full search again (the submap's own non-pinned alignment
//            edges are replaced by what the search finds).
enum class JobKind : int { kUpload = 1, kRealign = 2 };

// An alignment job for one submap version.
struct JobRecord {
  uint64_t job_id = 0;  // assigned by the database
  JobKind kind = JobKind::kUpload;
  std::string submap_id;
  uint32_t version = 0;
  JobState state = JobState::kQueued;
  std::string stage;   // current (or last) stage name
  std::string reason;  // failure reason, or outcome summary when done
  int64_t created_unix_ms = 0;
  int64_t updated_unix_ms = 0;
  // Several atlasd nodes on one PostgreSQL atlas: the node holding the job's lease and when the
  // lease runs out (Unix ms); "" and 0 when no node holds it (always so on SQLite).
  std::string owner_node;
  int64_t lease_expiry_unix_ms = 0;
};

// An atlasd node sharing a PostgreSQL atlas, as it registered itself.
struct NodeRecord {
  std::string node_id;  // unique per start of a node
  std::string host;     // host name
  int64_t pid = 0;
  std::string address;  // where its gRPC API listens (HOST:PORT)
  int64_t started_unix_ms = 0;
  int64_t heartbeat_unix_ms = 0;  // its last sign of life
};

}  // namespace atlas::storage
