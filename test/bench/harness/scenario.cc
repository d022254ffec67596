#include "scenario.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "bench_octree_io.h"
#include "bench_rng.h"

namespace atlas::bench {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kDegToRad = M_PI / 180.0;

// Calls fn(centre) for every full-resolution voxel of the leaf under `it`.
template <typename Iterator, typename Fn>
void ForEachVoxelCentre(const Iterator& it, double res, Fn&& fn) {
  const double size = it.getSize();
  const int span = std::max(1, static_cast<int>(std::lround(size / res)));
  const octomap::point3d c = it.getCoordinate();
  const Eigen::Vector3d first(c.x() - 0.5 * size + 0.5 * res, c.y() - 0.5 * size + 0.5 * res,
                              c.z() - 0.5 * size + 0.5 * res);
  for (int dx = 0; dx < span; ++dx) {
    for (int dy = 0; dy < span; ++dy) {
      for (int dz = 0; dz < span; ++dz)
        fn(Eigen::Vector3d(first + res * Eigen::Vector3d(dx, dy, dz)));
    }
  }
}

bool InHalfOpen(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (p.array() >= lo.array()).all() && (p.array() < hi.array()).all();
}

double ClippedVolume(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                     const alignment::Box& box) {
  const Eigen::Vector3d a = lo.cwiseMax(box.min);
  const Eigen::Vector3d b = hi.cwiseMin(box.max);
  const Eigen::Vector3d extent = (b - a).cwiseMax(0.0);
  return extent.x() * extent.y() * extent.z();
}

absl::StatusOr<alignment::Box> BoxFromJson(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 6) {
    return absl::InvalidArgumentError(what + ": want [xmin, ymin, zmin, xmax, ymax, zmax]");
  }
  alignment::Box box;
  for (int i = 0; i < 3; ++i) {
    box.min[i] = j[i].get<double>();
    box.max[i] = j[i + 3].get<double>();
  }
  if (!box.IsValid() || (box.Size().array() <= 0.0).any()) {
    return absl::InvalidArgumentError(what + ": empty or inverted box");
  }
  return box;
}

json BoxToJson(const alignment::Box& box) {
  return json::array(
      {box.min.x(), box.min.y(), box.min.z(), box.max.x(), box.max.y(), box.max.z()});
}

absl::StatusOr<ScenarioSpec> ParseScenario(const json& j) {
  ScenarioSpec spec;
  if (!j.is_object() || !j.contains("name")) {
    return absl::InvalidArgumentError("scenario without a name");
  }
  spec.name = j.at("name").get<std::string>();
  const std::string where = "scenario " + spec.name;
  try {
    const std::string kind = j.value("kind", "crop");
    if (kind == "file_pair") {
      spec.kind = ScenarioKind::kFilePair;
      spec.scene_file = j.at("scene").get<std::string>();
      spec.model_file = j.at("model").get<std::string>();
    } else if (kind == "crop") {
      spec.map = j.at("map").get<std::string>();
      spec.model_map = j.value("model_map", std::string());
      auto scene_box = BoxFromJson(j.at("scene_box"), where + " scene_box");
      if (!scene_box.ok()) return scene_box.status();
      auto model_box = BoxFromJson(j.at("model_box"), where + " model_box");
      if (!model_box.ok()) return model_box.status();
      spec.scene_box = *scene_box;
      spec.model_box = *model_box;
    } else {
      return absl::InvalidArgumentError(where + ": kind must be crop or file_pair");
    }
    if (j.contains("move")) {
      const json& move = j.at("move");
      for (int i = 0; i < 3; ++i) {
        spec.move_xyz[i] = move.at("xyz").at(i).get<double>();
        spec.move_rpy_deg[i] = move.at("rpy_deg").at(i).get<double>();
      }
    }
    spec.noise_sigma = j.value("noise_sigma", 0.0);
    spec.dropout = j.value("dropout", 0.0);
    spec.scene_noise_sigma = j.value("scene_noise_sigma", 0.0);
    spec.scene_dropout = j.value("scene_dropout", 0.0);
    spec.seed = j.value("seed", static_cast<uint64_t>(1));
    spec.overlapping = j.value("overlapping", true);
    spec.tags = j.value("tags", std::vector<std::string>());
    spec.note = j.value("note", std::string());
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(where + ": " + e.what());
  }
  if (spec.noise_sigma < 0.0 || spec.scene_noise_sigma < 0.0 || spec.dropout < 0.0 ||
      spec.dropout >= 1.0 || spec.scene_dropout < 0.0 || spec.scene_dropout >= 1.0) {
    return absl::InvalidArgumentError(where + ": noise must be >= 0, dropout in [0, 1)");
  }
  if (spec.kind == ScenarioKind::kCrop && spec.overlapping && !spec.model_map.empty() &&
      spec.model_map != spec.map) {
    return absl::InvalidArgumentError(where + ": crops of two maps cannot overlap");
  }
  if (spec.kind == ScenarioKind::kCrop && !spec.overlapping &&
      (spec.model_map.empty() || spec.model_map == spec.map) &&
      spec.scene_box.Intersects(spec.model_box)) {
    return absl::InvalidArgumentError(where +
                                      ": non-overlapping crops of one map must be disjoint");
  }
  return spec;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

alignment::Transform TransformFromXyzRpy(const Eigen::Vector3d& xyz,
                                         const Eigen::Vector3d& rpy_deg) {
  alignment::Transform T = alignment::Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(rpy_deg.x() * kDegToRad, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(rpy_deg.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy_deg.z() * kDegToRad, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = xyz;
  return T;
}

json TransformToJson(const alignment::Transform& T) {
  const std::array<double, 16> values = alignment::RowMajorFromMatrix(T.matrix());
  return json(std::vector<double>(values.begin(), values.end()));
}

absl::StatusOr<alignment::Transform> TransformFromJson(const json& values) {
  if (!values.is_array() || values.size() != 16) {
    return absl::InvalidArgumentError("a transform is 16 row-major numbers");
  }
  std::array<double, 16> row_major{};
  for (size_t i = 0; i < 16; ++i) row_major[i] = values[i].get<double>();
  const Eigen::Matrix4d m = alignment::MatrixFromRowMajor(row_major);
  if (!alignment::IsRigidTransform(m)) return absl::InvalidArgumentError("not a rigid transform");
  alignment::Transform T;
  T.matrix() = m;
  return T;
}

absl::StatusOr<Suite> LoadSuite(const std::string& path) {
  absl::StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseSuite(*text, std::filesystem::path(path).parent_path().string());
}

absl::StatusOr<Suite> ParseSuite(const std::string& json_text, const std::string& suite_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(std::string("suite is not JSON: ") + e.what());
  }
  Suite suite;
  suite.name = j.value("name", std::string("suite"));
  const fs::path data_dir(j.value("data_dir", std::string(".")));
  suite.data_dir =
      data_dir.is_absolute() ? data_dir.string() : (fs::path(suite_dir) / data_dir).string();
  if (!j.contains("scenarios") || !j.at("scenarios").is_array()) {
    return absl::InvalidArgumentError("suite has no \"scenarios\" array");
  }
  for (const json& s : j.at("scenarios")) {
    auto spec = ParseScenario(s);
    if (!spec.ok()) return spec.status();
    for (const ScenarioSpec& other : suite.scenarios) {
      if (other.name == spec->name)
        return absl::InvalidArgumentError("duplicate scenario " + spec->name);
    }
    suite.scenarios.push_back(*std::move(spec));
  }
  return suite;
}

std::unique_ptr<octomap::OcTree> CropAndMove(const octomap::OcTree& src,
                                             const CropMoveParams& params, CropMoveStats* stats) {
  const double res = src.getResolution();
  auto out = std::make_unique<octomap::OcTree>(res);
  out->setClampingThresMax(src.getClampingThresMax());
  out->setClampingThresMin(src.getClampingThresMin());
  out->setOccupancyThres(src.getOccupancyThres());
  out->setProbHit(src.getProbHit());
  out->setProbMiss(src.getProbMiss());

  const Eigen::Matrix3d R = params.T_dst_src.linear();
  const Eigen::Vector3d t = params.T_dst_src.translation();
  const Eigen::Matrix3d R_inv = R.transpose();
  std::vector<std::pair<Eigen::Vector3d, float>> occupied;  // output centre, log-odds
  CropMoveStats local;

  for (auto it = src.begin_leafs(), end = src.end_leafs(); it != end; ++it) {
    const double size = it.getSize();
    const octomap::point3d c = it.getCoordinate();
    const Eigen::Vector3d centre(c.x(), c.y(), c.z());
    // The leaf's cube clipped to the crop; both half-open, so neighbouring leaves never claim
    // the same output voxel.
    const Eigen::Vector3d lo = (centre.array() - 0.5 * size).matrix().cwiseMax(params.box.min);
    const Eigen::Vector3d hi = (centre.array() + 0.5 * size).matrix().cwiseMin(params.box.max);
    if ((lo.array() >= hi.array()).any()) continue;
    const bool is_occupied = src.isNodeOccupied(*it);
    const float log_odds = it->getLogOdds();

    const alignment::Box dst_bounds =
        alignment::TransformBox(params.T_dst_src, alignment::Box::FromCorners(lo, hi));
    octomap::OcTreeKey key_min, key_max;
    if (!out->coordToKeyChecked(dst_bounds.min.x(), dst_bounds.min.y(), dst_bounds.min.z(),
                                key_min) ||
        !out->coordToKeyChecked(dst_bounds.max.x(), dst_bounds.max.y(), dst_bounds.max.z(),
                                key_max)) {
      continue;  // outside the representable range: cannot happen for the suite's moves
    }
    for (unsigned kx = key_min[0]; kx <= key_max[0]; ++kx) {
      for (unsigned ky = key_min[1]; ky <= key_max[1]; ++ky) {
        for (unsigned kz = key_min[2]; kz <= key_max[2]; ++kz) {
          const octomap::OcTreeKey key(static_cast<octomap::key_type>(kx),
                                       static_cast<octomap::key_type>(ky),
                                       static_cast<octomap::key_type>(kz));
          const octomap::point3d q3 = out->keyToCoord(key);
          const Eigen::Vector3d q(q3.x(), q3.y(), q3.z());
          const Eigen::Vector3d p = R_inv * (q - t);
          if (!InHalfOpen(p, lo, hi)) continue;
          if (is_occupied) {
            occupied.emplace_back(q, log_odds);
          } else {
            out->setNodeValue(key, log_odds, true);
            ++local.free_written;
          }
        }
      }
    }
  }
  local.occupied_kept = occupied.size();

  // Dropout then noise, in leaf-iteration order (deterministic) from one seeded stream.
  Rng rng(params.seed);
  for (const auto& [q, log_odds] : occupied) {
    if (params.dropout > 0.0 && rng.Uniform() < params.dropout) {
      ++local.occupied_dropped;
      continue;
    }
    Eigen::Vector3d p = q;
    if (params.noise_sigma > 0.0) {
      p += params.noise_sigma * Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
    }
    octomap::OcTreeKey key;
    if (out->coordToKeyChecked(p.x(), p.y(), p.z(), key)) out->setNodeValue(key, log_odds, true);
  }
  out->updateInnerOccupancy();
  out->prune();
  if (stats != nullptr) *stats = local;
  return out;
}

OverlapStats MeasureOverlap(const octomap::OcTree& scene, const octomap::OcTree& model,
                            const alignment::Transform& T_scene_model) {
  OverlapStats stats;
  stats.v_scene = OccupiedVoxelCentres(scene).size();
  for (const Eigen::Vector3d& q_model : OccupiedVoxelCentres(model)) {
    ++stats.v_model;
    const Eigen::Vector3d p = T_scene_model * q_model;
    const octomap::OcTreeNode* node = scene.search(p.x(), p.y(), p.z());
    if (node != nullptr && scene.isNodeOccupied(node)) ++stats.v_overlap;
  }
  const size_t total = stats.v_scene + stats.v_model;
  stats.r = total == 0 ? 0.0 : static_cast<double>(stats.v_overlap) / static_cast<double>(total);
  return stats;
}

OverlapStats CleanOverlap(const octomap::OcTree& src, const alignment::Box& scene_box,
                          const alignment::Box& model_box) {
  OverlapStats stats;
  const double res = src.getResolution();
  for (auto it = src.begin_leafs(), end = src.end_leafs(); it != end; ++it) {
    if (!src.isNodeOccupied(*it)) continue;
    ForEachVoxelCentre(it, res, [&](const Eigen::Vector3d& p) {
      const bool in_scene = InHalfOpen(p, scene_box.min, scene_box.max);
      const bool in_model = InHalfOpen(p, model_box.min, model_box.max);
      stats.v_scene += in_scene;
      stats.v_model += in_model;
      stats.v_overlap += in_scene && in_model;
    });
  }
  const size_t total = stats.v_scene + stats.v_model;
  stats.r = total == 0 ? 0.0 : static_cast<double>(stats.v_overlap) / static_cast<double>(total);
  return stats;
}

double KnownBoxOverlap(const octomap::OcTree& src, const alignment::Box& scene_box,
                       const alignment::Box& model_box) {
  alignment::Box both;
  both.min = scene_box.min.cwiseMax(model_box.min);
  both.max = scene_box.max.cwiseMin(model_box.max);
  const bool intersect = (both.min.array() < both.max.array()).all();
  double v_scene = 0.0, v_model = 0.0, v_both = 0.0;
  for (auto it = src.begin_leafs(), end = src.end_leafs(); it != end; ++it) {
    const double half = 0.5 * it.getSize();
    const octomap::point3d c = it.getCoordinate();
    const Eigen::Vector3d lo(c.x() - half, c.y() - half, c.z() - half);
    const Eigen::Vector3d hi(c.x() + half, c.y() + half, c.z() + half);
    v_scene += ClippedVolume(lo, hi, scene_box);
    v_model += ClippedVolume(lo, hi, model_box);
    if (intersect) v_both += ClippedVolume(lo, hi, both);
  }
  return v_scene + v_model <= 0.0 ? 0.0 : v_both / (v_scene + v_model);
}

PairGeometry MeasurePairGeometry(const octomap::OcTree& scene, const octomap::OcTree& model,
                                 const alignment::Transform& T_scene_model) {
  PairGeometry geometry;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Eigen::Vector3d& p : OccupiedVoxelCentres(scene)) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const std::vector<Eigen::Vector3d> model_points = OccupiedVoxelCentres(model);
  for (const Eigen::Vector3d& q : model_points) {
    geometry.centroid_model += q;
    const Eigen::Vector3d p = T_scene_model * q;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!model_points.empty()) geometry.centroid_model /= static_cast<double>(model_points.size());
  if ((lo.array() <= hi.array()).all())
    geometry.extent_m = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  return geometry;
}

absl::Status GenerateScenario(const ScenarioSpec& spec, const std::string& suite_name,
                              const std::string& data_dir, const std::string& out_dir, bool dry_run,
                              json* truth) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path data(data_dir);
  const alignment::Transform T_model_map = spec.T_model_map();
  const alignment::Transform T_scene_model = T_model_map.inverse();
  json j;
  j["suite"] = suite_name;
  j["name"] = spec.name;
  j["kind"] = spec.kind == ScenarioKind::kFilePair ? "file_pair" : "crop";
  j["overlapping"] = spec.overlapping;
  j["move"] = {{"xyz", {spec.move_xyz.x(), spec.move_xyz.y(), spec.move_xyz.z()}},
               {"rpy_deg", {spec.move_rpy_deg.x(), spec.move_rpy_deg.y(), spec.move_rpy_deg.z()}}};
  j["T_model_map"] = TransformToJson(T_model_map);
  // The answer an aligner must give (for a non-overlapping pair: the pose the model was moved
  // by, for reference; the right answer there is "no match").
  j["T_scene_model"] = TransformToJson(T_scene_model);
  j["noise_sigma"] = spec.noise_sigma;
  j["dropout"] = spec.dropout;
  j["scene_noise_sigma"] = spec.scene_noise_sigma;
  j["scene_dropout"] = spec.scene_dropout;
  j["seed"] = spec.seed;
  j["tags"] = spec.tags;
  j["note"] = spec.note;
  j["overlap_definition"] =
      "r = v_overlap / (v_scene + v_model); v_*: occupied full-resolution voxels of the written "
      "maps; v_overlap: model occupied voxels that T_scene_model puts into scene occupied voxels";

  std::unique_ptr<octomap::OcTree> scene, model;
  if (spec.kind == ScenarioKind::kFilePair) {
    auto s = ReadOctreeFile((data / spec.scene_file).string());
    if (!s.ok()) return s.status();
    auto m = ReadOctreeFile((data / spec.model_file).string());
    if (!m.ok()) return m.status();
    scene = *std::move(s);
    model = *std::move(m);
    j["map"] = spec.scene_file;
    j["model_map"] = spec.model_file;
  } else {
    auto src = ReadOctreeFile((data / spec.map).string());
    if (!src.ok()) return src.status();
    std::unique_ptr<octomap::OcTree> model_src;
    if (!spec.model_map.empty() && spec.model_map != spec.map) {
      auto m = ReadOctreeFile((data / spec.model_map).string());
      if (!m.ok()) return m.status();
      model_src = *std::move(m);
    }
    const octomap::OcTree& msrc = model_src ? *model_src : **src;
    j["map"] = spec.map;
    j["model_map"] = spec.model_map.empty() ? spec.map : spec.model_map;
    j["scene_box"] = BoxToJson(spec.scene_box);
    j["model_box"] = BoxToJson(spec.model_box);
    if (model_src == nullptr) {
      const OverlapStats clean = CleanOverlap(**src, spec.scene_box, spec.model_box);
      j["overlap_clean"] = clean.r;
      j["overlap_known_boxes"] = KnownBoxOverlap(**src, spec.scene_box, spec.model_box);
      j["clean_counts"] = {
          {"v_scene", clean.v_scene}, {"v_model", clean.v_model}, {"v_overlap", clean.v_overlap}};
    } else {
      j["overlap_clean"] = 0.0;
      j["overlap_known_boxes"] = 0.0;
    }
    if (dry_run) {
      j["resolution"] = (*src)->getResolution();
      if (truth != nullptr) *truth = std::move(j);
      return absl::OkStatus();
    }
    CropMoveParams scene_params;
    scene_params.box = spec.scene_box;
    scene_params.noise_sigma = spec.scene_noise_sigma;
    scene_params.dropout = spec.scene_dropout;
    scene_params.seed = spec.seed * 2 + 1;
    CropMoveStats scene_stats;
    scene = CropAndMove(**src, scene_params, &scene_stats);
    CropMoveParams model_params;
    model_params.box = spec.model_box;
    model_params.T_dst_src = T_model_map;
    model_params.noise_sigma = spec.noise_sigma;
    model_params.dropout = spec.dropout;
    model_params.seed = spec.seed * 2;
    CropMoveStats model_stats;
    model = CropAndMove(msrc, model_params, &model_stats);
    j["model_dropped"] = model_stats.occupied_dropped;
    j["scene_dropped"] = scene_stats.occupied_dropped;
  }
  if (std::abs(scene->getResolution() - model->getResolution()) > 1e-9) {
    return absl::InvalidArgumentError(spec.name + ": scene and model resolutions differ");
  }
  j["resolution"] = scene->getResolution();
  const OverlapStats overlap = MeasureOverlap(*scene, *model, T_scene_model);
  // A pair of different maps has no truth to measure with; its overlap is 0 by construction.
  const bool same_source =
      spec.kind == ScenarioKind::kFilePair || spec.model_map.empty() || spec.model_map == spec.map;
  j["overlap"] = same_source ? overlap.r : 0.0;
  j["overlap_counts"] = {{"v_scene", overlap.v_scene},
                         {"v_model", overlap.v_model},
                         {"v_overlap", same_source ? overlap.v_overlap : 0}};
  j["scene_occupied"] = overlap.v_scene;
  j["model_occupied"] = overlap.v_model;
  const PairGeometry geometry = MeasurePairGeometry(*scene, *model, T_scene_model);
  j["model_centroid"] = {geometry.centroid_model.x(), geometry.centroid_model.y(),
                         geometry.centroid_model.z()};
  j["extent_m"] = geometry.extent_m;
  if (!dry_run) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) return absl::PermissionDeniedError("cannot create " + out_dir + ": " + ec.message());
    const fs::path out(out_dir);
    if (auto s = WriteOctreeBinary(*scene, (out / "scene.bt").string()); !s.ok()) return s;
    if (auto s = WriteOctreeBinary(*model, (out / "model.bt").string()); !s.ok()) return s;
    if (auto s = WritePly(OccupiedVoxelCentres(*scene), (out / "scene.ply").string()); !s.ok()) {
      return s;
    }
    if (auto s = WritePly(OccupiedVoxelCentres(*model), (out / "model.ply").string()); !s.ok()) {
      return s;
    }
    j["generation_seconds"] = Seconds(start);
    if (auto s = WriteTextFile((out / "truth.json").string(), j.dump(2) + "\n"); !s.ok()) return s;
  }
  if (truth != nullptr) *truth = std::move(j);
  return absl::OkStatus();
}

}  // namespace atlas::bench
