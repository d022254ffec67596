// Benchmark scenarios: a suite file (JSON) names pairs of maps to align; the generator cuts them
// out of real maps, moves the model, degrades it, and writes both maps with the ground truth.
//
// Suite file (JSON):
//   { "name": "public", "data_dir": "../../data",        // relative to the suite file
//     "scenarios": [
//       { "name": "fr079_corridor_east", "map": "fr_079.bt",
//         "scene_box": [xmin, ymin, zmin, xmax, ymax, zmax],   // metres, map frame
//         "model_box": [...],                                  // metres, map frame
//         "move": {"xyz": [x, y, z], "rpy_deg": [roll, pitch, yaw]},
//         "noise_sigma": 0.01, "dropout": 0.1, "seed": 7,      // applied to the model
//         "scene_noise_sigma": 0, "scene_dropout": 0,          // applied to the scene
//         "overlapping": true, "model_map": "other.bt",        // model from another map
//         "tags": ["corridor"], "note": "..." },
//       { "name": "thesis_fr079_t1", "kind": "file_pair",
//         "scene": "fr_079_t1/scene.ot", "model": "fr_079_t1/model.ot",
//         "move": {...} } ] }
//
// "move" is T with p_model = T p_map, R = Rx(roll) Ry(pitch) Rz(yaw) (the thesis's convention,
// Table 8.1); the scene stays in the map frame, so the truth is T_scene_model = inverse(T).
//
// Thread safety: free functions on values, safe to call concurrently.
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "atlas/alignment/box.h"
#include "atlas/alignment/frames.h"

namespace atlas::bench {

// T = [Rx(roll) Ry(pitch) Rz(yaw) | xyz]; angles in degrees, xyz in metres.
alignment::Transform TransformFromXyzRpy(const Eigen::Vector3d& xyz,
                                         const Eigen::Vector3d& rpy_deg);

enum class ScenarioKind { kCrop, kFilePair };

struct ScenarioSpec {
  std::string name;
  ScenarioKind kind = ScenarioKind::kCrop;
  std::string map;           // source map of the scene (kCrop), relative to the data dir
  std::string model_map;     // source map of the model; empty = `map`
  alignment::Box scene_box;  // crop of the scene, source-map frame, metres
  alignment::Box model_box;  // crop of the model, source-map frame, metres
  std::string scene_file;    // kFilePair: ready scene map, relative to the data dir
  std::string model_file;    // kFilePair: ready model map, relative to the data dir
  Eigen::Vector3d move_xyz = Eigen::Vector3d::Zero();      // metres
  Eigen::Vector3d move_rpy_deg = Eigen::Vector3d::Zero();  // degrees
  double noise_sigma = 0.0;        // std-dev of model occupied voxel jitter, metres
  double dropout = 0.0;            // fraction of model occupied voxels removed, [0, 1)
  double scene_noise_sigma = 0.0;  // the same for the scene, metres
  double scene_dropout = 0.0;      // the same for the scene, [0, 1)
  uint64_t seed = 1;               // noise and dropout are reproducible from this
  bool overlapping = true;         // false: the right answer is "no match"
  std::vector<std::string> tags;
  std::string note;

  // p_model = T_model_map p_map.
  alignment::Transform T_model_map() const { return TransformFromXyzRpy(move_xyz, move_rpy_deg); }
};

struct Suite {
  std::string name;
  std::string data_dir;  // absolute or relative to the working directory
  std::vector<ScenarioSpec> scenarios;
};

// suite_dir resolves a relative "data_dir"; INVALID_ARGUMENT naming the scenario and field.
absl::StatusOr<Suite> ParseSuite(const std::string& json_text, const std::string& suite_dir);

// Reads and parses the suite file at `path` (its folder resolves a relative "data_dir").
absl::StatusOr<Suite> LoadSuite(const std::string& path);

// Crop + move + degrade one map (the generator's core, thesis section 8.8.4).
struct CropMoveParams {
  alignment::Box box;  // crop, source frame: a voxel is kept if its source
                       // position lies in [min, max)
  alignment::Transform T_dst_src = alignment::Transform::Identity();
  double noise_sigma = 0.0;  // metres
  double dropout = 0.0;      // fraction of occupied voxels removed
  uint64_t seed = 1;
};
struct CropMoveStats {
  size_t occupied_kept = 0;     // occupied output voxels before noise and dropout
  size_t occupied_dropped = 0;  // removed by dropout
  size_t free_written = 0;      // free output voxels
};
// Inverse mapping, nearest neighbour: every output voxel whose centre q maps back to a source
// position p = T_dst_src^-1 q inside the crop takes the value of the source leaf holding p, so
// the moved map has no holes and no double writes. Occupied voxels are then dropped (Bernoulli,
// `dropout`) and jittered (each centre + N(0, sigma^2 I), re-inserted as occupied over whatever
// is there); free space is kept as moved. Unknown stays unknown.
std::unique_ptr<octomap::OcTree> CropAndMove(const octomap::OcTree& src,
                                             const CropMoveParams& params,
                                             CropMoveStats* stats = nullptr);

// The overlap of a pair, defined once here and recorded in truth.json:
//   r = v_overlap / (v_scene + v_model)
// v_scene, v_model: occupied voxels (full resolution) of the written scene and model maps;
// v_overlap: occupied model voxels whose centre, moved by the truth T_scene_model, falls in an
// occupied scene voxel. r = 0.5 when the two maps are the same; noise and dropout lower it.
struct OverlapStats {
  size_t v_scene = 0;
  size_t v_model = 0;
  size_t v_overlap = 0;
  double r = 0.0;
};
OverlapStats MeasureOverlap(const octomap::OcTree& scene, const octomap::OcTree& model,
                            const alignment::Transform& T_scene_model);
// The same r on the clean source map, before moving, noise and dropout: occupied source voxels
// whose centre lies in both boxes over those in each box.
OverlapStats CleanOverlap(const octomap::OcTree& src, const alignment::Box& scene_box,
                          const alignment::Box& model_box);
// Known-space overlap of the two crop boxes: known (free or occupied) volume in both boxes over
// the sum of the known volumes in each, same 0..0.5 scale.
double KnownBoxOverlap(const octomap::OcTree& src, const alignment::Box& scene_box,
                       const alignment::Box& model_box);

// Where a pair's data lies, recorded in truth.json: the point the pose error is judged at, and
// the pair's size for the time-against-size sweep.
struct PairGeometry {
  Eigen::Vector3d centroid_model = Eigen::Vector3d::Zero();  // mean occupied voxel centre of the
                                                             // model, model frame, metres
  double extent_m = 0.0;  // larger horizontal side of the bounding box of both maps' occupied
                          // voxels in the scene frame (the model moved by the truth), metres
};
PairGeometry MeasurePairGeometry(const octomap::OcTree& scene, const octomap::OcTree& model,
                                 const alignment::Transform& T_scene_model);

// Writes <out_dir>/{scene.bt, model.bt, scene.ply, model.ply, truth.json} for one scenario;
// on success `truth` holds what truth.json holds. With dry_run only the overlaps are computed.
absl::Status GenerateScenario(const ScenarioSpec& spec, const std::string& suite_name,
                              const std::string& data_dir, const std::string& out_dir, bool dry_run,
                              nlohmann::json* truth);

// Row-major 16 numbers of a transform (the JSON layout, as in frames.h).
nlohmann::json TransformToJson(const alignment::Transform& T);
absl::StatusOr<alignment::Transform> TransformFromJson(const nlohmann::json& values);

}  // namespace atlas::bench
