#include "atlas/alignment/aligner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <thread>

#include "atlas/alignment/frames.h"
#include "default_pipeline.h"
#include "gravity_leveling.h"
#include "map_signature.h"
#include "pipeline.h"
#include "pose_information.h"
#include "prepared_map_data.h"
#include "thesis_pipeline.h"

namespace atlas::alignment {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Occupied volume in voxels (pruned leaves count for every voxel they cover).
uint64_t OccupiedVoxels(const octomap::OcTree& tree) {
  const unsigned depth = tree.getTreeDepth();
  uint64_t count = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) count += 1ull << (3 * (depth - it.getDepth()));
  }
  return count;
}

bool IsDefault(std::string_view method) {
  return method == "default" || method == kDefaultMethodAlias;
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p.cast<double>();
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

// Every numeric entry of `table` within its range; `prefix` names the key in the message.
absl::Status CheckRanges(const ParamTable& table, const std::string& prefix) {
  for (const ParamRef& ref : table) {
    double value = 0;
    if (auto* d = std::get_if<double*>(&ref.target)) {
      value = **d;
    } else if (auto* i = std::get_if<int*>(&ref.target)) {
      value = **i;
    } else {
      continue;
    }
    if (!std::isfinite(value) || value < ref.min || value > ref.max) {
      return absl::InvalidArgumentError(
          "parameter '" + prefix + ref.key + "' = " + std::to_string(value) + " is out of range [" +
          std::to_string(ref.min) + ", " + std::to_string(ref.max) + "]");
    }
  }
  return absl::OkStatus();
}

absl::Status CheckTree(const octomap::OcTree& tree) {
  if (!(tree.getResolution() > 0)) {
    return absl::InvalidArgumentError("the octree has no valid resolution");
  }
  if (tree.getNumLeafNodes() == 0) return absl::InvalidArgumentError("the octree is empty");
  return absl::OkStatus();
}

using PreparedData = absl::StatusOr<std::shared_ptr<const PreparedMap::Data>>;

// `grid`: see PrepareYawMap (default method only).
PreparedData PrepareData(const octomap::OcTree& tree, const AlignerParams& params, int threads,
                         const PipelineContext& context, GridHandoff* grid = nullptr) {
  if (absl::Status bad = CheckTree(tree); !bad.ok()) return bad;
  auto data = std::make_shared<PreparedMap::Data>();
  data->method = params.method;
  data->resolution = tree.getResolution();
  data->occupied_voxels = OccupiedVoxels(tree);
  if (IsDefault(params.method)) {
    absl::StatusOr<std::unique_ptr<YawMap>> yaw =
        PrepareYawMap(tree, params.yaw, threads, context, grid);
    if (!yaw.ok()) return yaw.status();
    data->signature =
        ComputeSignature((*yaw)->points_level, (*yaw)->normals_level, (*yaw)->working_resolution);
    data->centroid = (*yaw)->centroid;
    data->size_bytes = (*yaw)->SizeBytes();
    data->yaw = std::move(*yaw);
  } else {
    absl::StatusOr<std::unique_ptr<ThesisMap>> thesis =
        PrepareThesisMap(tree, params.thesis, threads, context);
    if (!thesis.ok()) return thesis.status();
    const StageCloud& cloud = (*thesis)->preprocessed.cloud;
    // The thesis clouds are not leveled; the signature needs them leveled like the default's.
    const LevelingResult level = GravityLeveler(params.yaw.level).Estimate(cloud.normals);
    const Eigen::Matrix3f R = level.R_level_map.cast<float>();
    std::vector<Eigen::Vector3f> points(cloud.points.size()), normals(cloud.normals.size());
    for (size_t i = 0; i < points.size(); ++i) points[i] = R * cloud.points[i];
    for (size_t i = 0; i < normals.size(); ++i) normals[i] = R * cloud.normals[i];
    data->signature = ComputeSignature(points, normals, data->resolution);
    data->centroid = Centroid(cloud.points);
    data->size_bytes = (*thesis)->SizeBytes();
    data->thesis = std::move(*thesis);
  }
  data->size_bytes += sizeof(PreparedMap::Data) + data->method.capacity() +
                      data->signature.histogram.capacity() * sizeof(float);
  return std::shared_ptr<const PreparedMap::Data>(std::move(data));
}

// Two threads, one map each. The verification grid needs only the tree: when the smaller map
// (by octree nodes) is done first, its thread builds the larger map's grid while the other thread
// is still on the larger map's clouds.
void PrepareBoth(const AlignerParams& params, const octomap::OcTree& scene,
                 const octomap::OcTree& model, int threads, const PipelineContext& context,
                 PreparedData prepared[2]) {
  const int larger = model.size() >= scene.size() ? 1 : 0;
  const octomap::OcTree* trees[2] = {&scene, &model};
  const bool handoff = IsDefault(params.method) && CheckTree(*trees[larger]).ok();
  GridHandoff grid(*trees[larger], params.yaw.verify);
  std::thread worker([&] {
    prepared[larger] =
        PrepareData(*trees[larger], params, threads / 2, context, handoff ? &grid : nullptr);
  });
  prepared[1 - larger] = PrepareData(*trees[1 - larger], params, threads - threads / 2, context);
  if (handoff) grid.BuildIfUnclaimed(context.ShouldStop());
  worker.join();
}

AlignReason ReasonOfStatus(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kCancelled:
      return AlignReason::kCancelled;
    case absl::StatusCode::kDeadlineExceeded:
      return AlignReason::kOutOfTime;
    default:
      return AlignReason::kInvalidInput;
  }
}

AlignResult Failed(const std::string& method, AlignReason code, std::string reason) {
  AlignResult result;
  result.method = method;
  ApplyRefusal(Refusal{code, std::move(reason)}, &result);
  return result;
}

// The pipelines take the smaller map (by occupied voxels) as the scene; their answer comes back
// in those terms and is turned into the caller's here.
struct Roles {
  const PreparedMap::Data* scene;
  const PreparedMap::Data* model;
  bool swapped;
};

Roles ChooseRoles(const PreparedMap& scene, const PreparedMap& model) {
  const bool swapped = scene.occupied_voxels() > model.occupied_voxels();
  return swapped ? Roles{&model.data(), &scene.data(), true}
                 : Roles{&scene.data(), &model.data(), false};
}

void ToCallerTerms(const Roles& roles, AlignResult* inner) {
  inner->scores["swapped"] = roles.swapped ? 1.0 : 0.0;
  if (!roles.swapped) return;
  // inner T is T_model_scene in the caller's names.
  const Transform T_inner(inner->T_scene_model);
  inner->information = InvertPoseInformation(inner->information, T_inner, roles.model->centroid,
                                             roles.scene->centroid);
  inner->T_scene_model = T_inner.inverse().matrix();
}

// Empty when both maps were prepared by a pipeline this aligner runs.
std::string Incompatible(const PreparedMap& map, bool want_thesis, const char* role) {
  if (map.SizeBytes() == 0) return std::string("the ") + role + " map holds no prepared data";
  const bool is_thesis = map.data().thesis != nullptr;
  if (is_thesis == want_thesis) return "";
  return std::string("the ") + role + " map was prepared for method '" + map.method() +
         "', which this aligner cannot use";
}

PipelineContext MakeContext(const AlignerParams& params, const RunOptions& options) {
  const double budget =
      options.time_budget_seconds > 0 ? options.time_budget_seconds : params.time_budget_seconds;
  const int threads = options.threads > 0 ? options.threads : params.threads;
  return PipelineContext(budget, threads, &options.progress, options.cancel);
}

// Aligns two prepared maps under `context`, the answer in the caller's terms.
AlignResult AlignPrepared(const AlignerParams& params, const PreparedMap& scene,
                          const PreparedMap& model, const std::optional<PosePrior>& prior,
                          const PipelineContext& context) {
  const bool thesis = !IsDefault(params.method);
  for (const std::string& why :
       {Incompatible(scene, thesis, "scene"), Incompatible(model, thesis, "model")}) {
    if (!why.empty()) return Failed(params.method, AlignReason::kInvalidInput, why);
  }
  const Roles roles = ChooseRoles(scene, model);
  std::optional<PosePrior> inner_prior = prior;
  if (inner_prior && roles.swapped) inner_prior->T_scene_model = prior->T_scene_model.inverse();
  AlignResult inner = thesis ? RunThesisPipeline(params.method, *roles.scene->thesis,
                                                 *roles.model->thesis, params.thesis, context)
                             : RunDefaultPipeline(*roles.scene->yaw, *roles.model->yaw, params.yaw,
                                                  context, inner_prior ? &*inner_prior : nullptr);
  inner.method = params.method;
  ToCallerTerms(roles, &inner);
  return inner;
}

}  // namespace

uint64_t PreparedMap::SizeBytes() const { return data_ ? data_->size_bytes : 0; }
double PreparedMap::resolution() const { return data_ ? data_->resolution : 0.0; }
uint64_t PreparedMap::occupied_voxels() const { return data_ ? data_->occupied_voxels : 0; }
const MapSignature& PreparedMap::signature() const {
  static const MapSignature kEmpty;
  return data_ ? data_->signature : kEmpty;
}
const std::string& PreparedMap::method() const {
  static const std::string kNone;
  return data_ ? data_->method : kNone;
}

absl::StatusOr<Aligner> Aligner::Create(AlignerParams params) {
  const std::vector<std::string> names = MethodNames();
  if (std::find(names.begin(), names.end(), params.method) == names.end()) {
    return absl::InvalidArgumentError("parameter 'method': unknown method '" + params.method + "'");
  }
  if (params.threads < 1 || params.threads > 256) {
    return absl::InvalidArgumentError("parameter 'threads' = " + std::to_string(params.threads) +
                                      " is out of range [1, 256]");
  }
  if (!std::isfinite(params.time_budget_seconds) || params.time_budget_seconds < 0) {
    return absl::InvalidArgumentError("parameter 'time_budget_seconds' must be >= 0");
  }
  AlignerParams copy = params;  // the tables point into what they check
  if (absl::Status s = CheckRanges(YawSearchParamTable(copy.yaw), "yaw."); !s.ok()) return s;
  if (absl::Status s = CheckRanges(ThesisParamTable(copy.thesis), "thesis."); !s.ok()) return s;
  return Aligner(std::move(params));
}

std::vector<std::string> Aligner::MethodNames() {
  std::vector<std::string> names = {"default", kDefaultMethodAlias};
  for (auto& name : ThesisMethodNames()) names.push_back(std::move(name));
  return names;
}

absl::StatusOr<PreparedMap> Aligner::Prepare(const octomap::OcTree& tree,
                                             const RunOptions& options) const {
  const PipelineContext context = MakeContext(params_, options);
  if (absl::Status stop = context.StopStatus("prepare"); !stop.ok()) return stop;
  absl::StatusOr<std::shared_ptr<const PreparedMap::Data>> data =
      PrepareData(tree, params_, context.threads(), context);
  if (!data.ok()) return data.status();
  return PreparedMap(std::move(*data));
}

AlignResult Aligner::Align(const PreparedMap& scene, const PreparedMap& model,
                           const AlignOptions& options) const {
  const auto start = Clock::now();
  AlignResult result =
      AlignPrepared(params_, scene, model, options.prior, MakeContext(params_, options));
  result.total_seconds = SecondsSince(start);
  return result;
}

AlignResult Aligner::Refine(const PreparedMap& scene, const PreparedMap& model,
                            const Transform& T_guess_scene_model, const RunOptions& options) const {
  const auto start = Clock::now();
  const PipelineContext context = MakeContext(params_, options);
  AlignResult result;
  if (!IsDefault(params_.method)) {
    result = Failed(
        params_.method, AlignReason::kInvalidInput,
        "Refine() is implemented for the default pipeline only, not for '" + params_.method + "'");
  } else if (std::string why =
                 Incompatible(scene, false, "scene") + Incompatible(model, false, "model");
             !why.empty()) {
    result = Failed(params_.method, AlignReason::kInvalidInput, why);
  } else {
    const Roles roles = ChooseRoles(scene, model);
    const Transform guess = roles.swapped ? T_guess_scene_model.inverse() : T_guess_scene_model;
    result = RefineDefault(*roles.scene->yaw, *roles.model->yaw, guess, params_.yaw, context);
    result.method = params_.method;
    ToCallerTerms(roles, &result);
  }
  result.total_seconds = SecondsSince(start);
  return result;
}

AlignResult Aligner::Align(const octomap::OcTree& scene, const octomap::OcTree& model,
                           const AlignOptions& options) const {
  const auto start = Clock::now();
  const PipelineContext context = MakeContext(params_, options);
  AlignResult timing;
  PreparedData prepared[2];
  {
    // Both maps at once when the budget has two threads; together they use the whole budget.
    context.Report("prepare", 0.0);
    StageTimer timer(timing, "prepare");
    const int threads = context.threads();
    if (threads >= 2) {
      PrepareBoth(params_, scene, model, threads, context, prepared);
    } else {
      prepared[0] = PrepareData(scene, params_, 1, context);
      if (prepared[0].ok()) prepared[1] = PrepareData(model, params_, 1, context);
    }
  }
  AlignResult result;
  if (!prepared[0].ok() || !prepared[1].ok()) {
    const absl::Status& bad = prepared[0].ok() ? prepared[1].status() : prepared[0].status();
    const char* which = prepared[0].ok() ? "model: " : "scene: ";
    const bool stopped = absl::IsCancelled(bad) || absl::IsDeadlineExceeded(bad);
    result = Failed(params_.method, ReasonOfStatus(bad),
                    (stopped ? "" : which) + std::string(bad.message()));
  } else {
    result = AlignPrepared(params_, PreparedMap(*prepared[0]), PreparedMap(*prepared[1]),
                           options.prior, context);
  }
  result.stage_seconds.insert(result.stage_seconds.begin(), timing.stage_seconds.begin(),
                              timing.stage_seconds.end());
  result.total_seconds = SecondsSince(start);
  return result;
}

}  // namespace atlas::alignment
