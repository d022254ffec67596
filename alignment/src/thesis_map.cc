#include "thesis_map.h"

#include "atlas/alignment/octree_cloud.h"
#include "thesis_cloud.h"

namespace atlas::alignment {

uint64_t ThesisMap::SizeBytes() const {
  const StageCloud& cloud = preprocessed.cloud;
  uint64_t bytes = sizeof(ThesisMap);
  bytes += cloud.points.capacity() * sizeof(Eigen::Vector3f);
  bytes += cloud.normals.capacity() * sizeof(Eigen::Vector3f);
  bytes += cloud.probabilities.capacity() * sizeof(float);
  bytes += verify.sample.capacity() * sizeof(Eigen::Vector3f);
  if (verify.grid) bytes += sizeof(OccupancyGrid) + verify.grid->size();
  return bytes;
}

absl::StatusOr<std::unique_ptr<ThesisMap>> PrepareThesisMap(const octomap::OcTree& tree,
                                                            const ThesisParams& params, int threads,
                                                            const PipelineContext& context) {
  auto map = std::make_unique<ThesisMap>();
  const StageCloud raw = FromOccupancyCloud(OctreeToCloud(tree));
  map->occupied_points = raw.size();
  if (params.scores.occupancy_check) map->verify = MakeVerifyData(tree, raw.points, params.verify);
  if (absl::Status stop = context.StopStatus("preprocess"); !stop.ok()) return stop;
  if (raw.size() >= 3) map->preprocessed = Preprocess(raw, params.preprocess, threads);
  return map;
}

}  // namespace atlas::alignment
