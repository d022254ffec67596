// The thesis pipelines (2021 thesis, chapter 8) on maps prepared by PrepareThesisMap (occupied
// voxels preprocessed, 8.5.1): scene keypoints and descriptors, global registration (SAC-IA or
// GCC) per model block, local refinement (ICP, OICP or NDT), and validation by the fitness
// scores f_s, f_s1, f_s2, then (our addition) occupancy verification. Private to the library;
// the facade dispatches the method names below.
//
// The scene is the smaller map; the model is cut into blocks, each registered to the scene.
// Result scores: "f_s", "f_s1", "f_s2" (m^2), "fitness" (refinement mean squared error, m^2),
// "inliers", "model_points", "blocks_tried", "block_index", and the verification's scores.
//
// Thread safety: RunThesisPipeline is safe to call concurrently (no shared state).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "atlas/alignment/aligner.h"
#include "atlas/alignment/thesis_params.h"
#include "pipeline.h"
#include "thesis_map.h"

namespace atlas::alignment {

// "thesis-sacia-icp" (the thesis default: ISS + SHOT + SAC-IA + ICP) first.
std::vector<std::string> ThesisMethodNames();

AlignResult RunThesisPipeline(std::string_view method, const ThesisMap& scene,
                              const ThesisMap& model, const ThesisParams& params,
                              const PipelineContext& context);

}  // namespace atlas::alignment
