// Everything the thesis pipelines derive from one map before registration, built once
// (Aligner::Prepare) and read by every alignment of that map in either role: the preprocessed
// cloud with normals (thesis 8.5.1) and, for the occupancy check, the verification grid.
// Private to the library.
//
// Thread safety: ThesisMap is immutable once built; PrepareThesisMap may be called
// concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>

#include "absl/status/statusor.h"
#include "atlas/alignment/thesis_params.h"
#include "occupancy_verifier.h"
#include "pipeline.h"
#include "preprocess.h"

namespace atlas::alignment {

struct ThesisMap {
  size_t occupied_points = 0;  // occupied voxel centres before preprocessing
  PreprocessResult preprocessed;
  VerifyData verify;  // empty grid unless ThesisScoreParams::occupancy_check

  uint64_t SizeBytes() const;
};

// Stops with CANCELLED / DEADLINE_EXCEEDED when the context says so between steps.
absl::StatusOr<std::unique_ptr<ThesisMap>> PrepareThesisMap(const octomap::OcTree& tree,
                                                            const ThesisParams& params, int threads,
                                                            const PipelineContext& context);

}  // namespace atlas::alignment
