// The parts of the default pipeline that the global search (RunDefaultPipeline) and the local
// refinement from a guess (RefineDefault) share: one scene/model pair with its verifier and ICP
// target, the pose hypotheses, and the acceptance of a pose (final refinement, pinned-pose and
// shifted re-verification checks, information, scores). Private to the library.
//
// Thread safety: DefaultPair is immutable after construction; its const methods may be called
// concurrently. AcceptPose writes only into the given result.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/yaw_search_params.h"
#include "occupancy_verifier.h"
#include "pipeline.h"
#include "point_to_plane_icp.h"
#include "yaw_map.h"
#include "yaw_search.h"

namespace atlas::alignment {

// One pose hypothesis, from the yaw search or from a given guess.
struct Candidate {
  YawHypothesis peak;
  int rank = 0;  // of the yaw peak, 0 = top
  double dz = 0.0;
  IcpResult icp;                                                    // in the leveled frames
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  // original map frames
  Verification verification;
  bool evaluated = false;
  bool finest_skipped = false;  // judged after the coarse ICP levels (hopeless there)
};

class DefaultPair {
 public:
  DefaultPair(const YawMap& scene, const YawMap& model, const YawSearchParams& params,
              const PipelineContext& context);
  DefaultPair(const DefaultPair&) = delete;
  DefaultPair& operator=(const DefaultPair&) = delete;

  const YawMap& scene() const { return scene_; }
  const YawMap& model() const { return model_; }
  const YawSearchParams& params() const { return params_; }
  const PipelineContext& context() const { return context_; }
  const PointToPlaneIcp& icp() const { return icp_; }
  StopPredicate ShouldStop() const {
    return [this] { return context_.ShouldStop(); };
  }

  // T_scene_model in the maps' own frames from a pose between the leveled frames, and back.
  Eigen::Isometry3d FromLevel(const Eigen::Isometry3d& T_ls_lm) const;
  Eigen::Isometry3d ToLevel(const Eigen::Isometry3d& T_scene_model) const;
  Verification Verify(const Eigen::Isometry3d& T_scene_model) const;
  // ICP from T_ls_lm (all levels), then verification; fills c->icp, T_scene_model,
  // verification, evaluated (false when stopped). A hypothesis that is hopeless after the
  // coarse levels (IcpParams::skip_finest) is verified there instead.
  void RefineAndVerify(const Eigen::Isometry3d& T_ls_lm, Candidate* c) const;

  // Distance of the model centroid under a and b, metres: the same hypothesis when both this and
  // the rotation between them are small. Measured at the frame origin instead, a few tenths of
  // a degree of tilt on a map 200 m from its origin would make the same overlap "distinct".
  double CentroidDistance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const;
  bool SamePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const;

 private:
  // Verifies the pose after the coarse levels; true (and c filled) when it is hopeless there.
  bool SkipsFinestLevel(const IcpResult& coarse, Candidate* c) const;

  const YawMap& scene_;
  const YawMap& model_;
  const YawSearchParams& params_;
  const PipelineContext& context_;
  // Centroid distance under which two poses are one: the metres or the voxels of the coarser
  // map, whichever is more.
  double distinct_translation_;
  OccupancyVerifier verifier_;
  VerifyMap scene_v_, model_v_;
  PointToPlaneIcp icp_;
  IcpSource model_sampled_;  // the model points every hypothesis's ICP uses
};

// Refuses maps whose working clouds are too small to align; exports their sizes and tilts.
StageOutcome CheckPointCounts(const YawMap& scene, const YawMap& model, AlignResult* result);

// Accepts a verified pose or refuses it: a last ICP level with full-resolution model points
// (kept only if it still passes and stays the same pose), then the pinned-pose check on the
// translational constraint ratio and the shifted re-verification. Fills T_scene_model,
// information, overlap, verification_score and the scores; returns the refusal if any.
StageOutcome AcceptPose(const DefaultPair& pair, const Candidate& best, AlignResult* result);

}  // namespace atlas::alignment
