// The alignment facade: given two octrees from different robots, finds T_scene_model or says,
// with a reason code, that they do not match. A wrong merge is worse than none, so every accepted
// pose passed occupancy-aware validation, also when it was refined from a given guess.
//
// Server use: Prepare() each submap version once (the PreparedMap is immutable and may be shared
// between threads and cached by its SizeBytes()), then Align() or Refine() prepared pairs as often
// as needed. Offline use: the Align(tree, tree) overload prepares both and aligns.
//
// Thread safety: Aligner is immutable after Create(); every method may be called concurrently.
// PreparedMap is immutable and thread-safe. CancelToken is thread-safe.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/alignment/aligner_params.h"
#include "atlas/alignment/frames.h"

namespace atlas::alignment {

// Why an alignment did not produce an accepted pose. kNone on success.
enum class AlignReason : int {
  kNone = 0,
  kInvalidInput = 1,        // empty map, bad resolution, a prepared map of another method
  kTooFewPoints = 2,        // not enough occupied structure to align
  kNoHypothesis = 3,        // the search produced no candidate pose
  kNoOverlap = 4,           // no candidate passed occupancy verification
  kAmbiguous = 5,           // two distinct poses pass with scores too close to tell apart
  kUnconstrained = 6,       // the pose can slide along the overlap's surfaces
  kOutOfTime = 7,           // the time budget ran out
  kCancelled = 8,           // the cancel token was set
  kRefinementDiverged = 9,  // Refine(): the pose moved farther from the guess than allowed
};
// "none", "invalid_input", "too_few_points", "no_hypothesis", "no_overlap", "ambiguous",
// "unconstrained", "out_of_time", "cancelled", "refinement_diverged".
std::string_view AlignReasonName(AlignReason reason);

// Set from any thread to stop a running Align()/Refine()/Prepare() at its next check (stages
// check it between hypotheses and iterations, so it takes effect within a fraction of a second).
class CancelToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// Called from the aligning thread(s) as stages start; fraction in [0, 1] is a rough overall
// progress. Must be thread-safe when the thread budget is above 1.
using ProgressCallback = std::function<void(std::string_view stage, double fraction)>;

// Per-call limits. Zero values take the AlignerParams defaults.
struct RunOptions {
  int threads = 0;                      // thread budget of this call; 0 = AlignerParams::threads
  double time_budget_seconds = 0;       // wall clock for this call, s; 0 = AlignerParams's
  const CancelToken* cancel = nullptr;  // not owned; may be null
  ProgressCallback progress;            // may be empty
};

// Where to search when something is known about the pose. Without a prior, Align() searches
// globally (every yaw, every shift).
struct PosePrior {
  Transform T_scene_model = Transform::Identity();  // the guess
  double max_translation = 2.0;  // metres: how far from the guess the answer may lie
  double max_rotation_deg = 15;  // degrees: how far from the guess the answer may turn
};

struct AlignOptions : RunOptions {
  std::optional<PosePrior> prior;  // none = global search
};

// A compact, rotation-invariant description of a prepared map used to rank candidate pairs
// cheaply before aligning them (higher similarity = more worth aligning first).
struct MapSignature {
  std::vector<float> histogram;  // normalised; comparable between maps of any resolution
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // leveled bounding-box size, metres
  double resolution = 0.0;                           // metres
};
// In [0, 1]; 1 for identical signatures.
double SignatureSimilarity(const MapSignature& a, const MapSignature& b);

// Everything the aligner derives from one map (clouds, normals, free samples, levelling,
// verification grid, signature), built once by Aligner::Prepare().
class PreparedMap {
 public:
  struct Data;  // defined inside the library
  explicit PreparedMap(std::shared_ptr<const Data> data) : data_(std::move(data)) {}

  uint64_t SizeBytes() const;  // memory held, for byte-bounded caches
  double resolution() const;   // metres, of the source octree
  uint64_t occupied_voxels() const;
  const MapSignature& signature() const;
  const std::string& method() const;  // the method it was prepared for
  const Data& data() const { return *data_; }

 private:
  std::shared_ptr<const Data> data_;
};

struct AlignResult {
  bool success = false;
  Eigen::Matrix4d T_scene_model = Eigen::Matrix4d::Identity();  // model coords -> scene frame
  // Information of the pose (inverse covariance), 6x6 over a small perturbation of the model
  // pose applied in the scene frame: (rx, ry, rz) in radians about the model centroid, then
  // (tx, ty, tz) in metres. Zero when the pipeline could not estimate it.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  double overlap = 0.0;  // share of the smaller map's occupied voxels in the overlap
  // Occupancy verification of the returned pose: both maps' overlap shares minus a conflict
  // penalty, at most 2.
  double verification_score = 0.0;
  double runner_up_score = 0.0;  // best distinct passing pose's score; 0 when none
  AlignReason reason_code = AlignReason::kNone;
  std::string reason;                    // empty on success; a readable sentence otherwise
  std::string method;                    // the pipeline that ran
  std::map<std::string, double> scores;  // every score by name (documented per pipeline)
  std::vector<std::pair<std::string, double>> stage_seconds;  // in the order the stages ran
  double total_seconds = 0.0;
};

class Aligner {
 public:
  // INVALID_ARGUMENT for an unknown method or a parameter out of range (naming it).
  static absl::StatusOr<Aligner> Create(AlignerParams params);

  // The names accepted by AlignerParams::method, "default" first.
  static std::vector<std::string> MethodNames();

  // Derives everything alignment needs from one map. INVALID_ARGUMENT for a tree without
  // resolution or known voxels; CANCELLED / DEADLINE_EXCEEDED per the options.
  absl::StatusOr<PreparedMap> Prepare(const octomap::OcTree& tree,
                                      const RunOptions& options = {}) const;

  // Global search (or a search around options.prior), then local refinement and verification.
  AlignResult Align(const PreparedMap& scene, const PreparedMap& model,
                    const AlignOptions& options = {}) const;

  // Local refinement from T_guess and the same occupancy verification as Align(), so a given
  // pose is checked, not trusted. Fails (kNoOverlap, kUnconstrained, kRefinementDiverged, ...)
  // when the refined pose does not validate.
  AlignResult Refine(const PreparedMap& scene, const PreparedMap& model,
                     const Transform& T_guess_scene_model, const RunOptions& options = {}) const;

  // Offline convenience: Prepare() both, then Align().
  AlignResult Align(const octomap::OcTree& scene, const octomap::OcTree& model,
                    const AlignOptions& options = {}) const;

  const AlignerParams& params() const { return params_; }

 private:
  explicit Aligner(AlignerParams params) : params_(std::move(params)) {}
  AlignerParams params_;
};

}  // namespace atlas::alignment
