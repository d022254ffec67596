#include "terrain_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "key_index.h"
#include "map_cloud.h"

namespace atlas::alignment {
namespace {

// The lowest horizontal-surface height per column, then the ground layer above it.
struct GroundCell {
  float lowest = std::numeric_limits<float>::max();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
};

uint64_t ColumnKey(const Eigen::Vector3f& p, double inv_cell) {
  return PackCell(static_cast<int64_t>(std::floor(p.x() * inv_cell)),
                  static_cast<int64_t>(std::floor(p.y() * inv_cell)), 0);
}

// Mean heights of the columns on the frame's cells; NaN where no column is.
Raster HeightImage(const std::vector<Eigen::Vector3f>& ground, const Eigen::Matrix2f& R,
                   const Eigen::Vector2f& shift, const Eigen::Vector2f& origin,
                   const SearchFrame& f) {
  Raster sum = f.Blank(), count = f.Blank();
  const float cell = static_cast<float>(f.cell);
  for (const auto& g : ground) {
    const Eigen::Vector2f q = R * g.head<2>() + shift - origin;
    const int x = static_cast<int>(std::floor(q.x() / cell));
    const int y = static_cast<int>(std::floor(q.y() / cell));
    if (x < 0 || y < 0 || x >= f.nx || y >= f.ny) continue;
    sum.at(x, y) += g.z();
    count.at(x, y) += 1.0f;
  }
  for (size_t i = 0; i < sum.v.size(); ++i) {
    sum.v[i] = count.v[i] > 0 ? sum.v[i] / count.v[i] : std::numeric_limits<float>::quiet_NaN();
  }
  return sum;
}

// Central differences where both neighbours have ground, capped at max_slope; zero elsewhere.
void Slopes(const Raster& h, double cell, double max_slope, Raster* gx, Raster* gy) {
  const float inv = static_cast<float>(0.5 / cell), cap = static_cast<float>(max_slope);
  for (int y = 1; y + 1 < h.ny; ++y) {
    for (int x = 1; x + 1 < h.nx; ++x) {
      if (std::isnan(h.at(x, y))) continue;
      const float dx = (h.at(x + 1, y) - h.at(x - 1, y)) * inv;
      const float dy = (h.at(x, y + 1) - h.at(x, y - 1)) * inv;
      if (std::isnan(dx) || std::isnan(dy)) continue;
      const float norm = std::hypot(dx, dy);
      const float scale = norm > cap ? cap / norm : 1.0f;
      gx->at(x, y) = dx * scale;
      gy->at(x, y) = dy * scale;
    }
  }
}

double Energy(const Raster& gx, const Raster& gy, double cell) {
  double sum = 0;
  for (size_t i = 0; i < gx.v.size(); ++i) sum += gx.v[i] * gx.v[i] + gy.v[i] * gy.v[i];
  return sum * cell * cell;
}

// The two images a ground gives, turned by R and moved by `shift`.
void RenderSlopes(const std::vector<Eigen::Vector3f>& ground, const SearchFrame& f,
                  double max_slope, const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
                  const Eigen::Vector2f& origin, Raster* gx, Raster* gy) {
  Slopes(HeightImage(ground, R, shift, origin, f), f.cell, max_slope, gx, gy);
}

}  // namespace

PeakParams TerrainPeaks(const TerrainParams& p) {
  return PeakParams{p.peaks_per_yaw, p.nms_radius, p.nms_yaw_deg, p.top_k};
}

std::vector<Eigen::Vector3f> GroundColumns(const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<Eigen::Vector3f>& normals,
                                           const TerrainParams& params) {
  const double inv_cell = 1.0 / params.column_cell;
  const float min_z = static_cast<float>(params.horizontal_normal_min_z);
  // Ground points and their column index, in one pass.
  KeyIndex columns;
  std::vector<std::pair<uint32_t, uint32_t>> ground;  // column, point
  for (size_t i = 0; i < points.size(); ++i) {
    if (normals[i].squaredNorm() < 0.5f || std::abs(normals[i].z()) < min_z) continue;
    ground.emplace_back(columns.Insert(ColumnKey(points[i], inv_cell)), static_cast<uint32_t>(i));
  }
  std::vector<GroundCell> cells(columns.size());
  for (const auto& [column, i] : ground) {
    cells[column].lowest = std::min(cells[column].lowest, points[i].z());
  }
  const float layer = static_cast<float>(params.layer);
  for (const auto& [column, i] : ground) {
    GroundCell& c = cells[column];
    if (points[i].z() > c.lowest + layer) continue;
    c.sum += points[i].cast<double>();
    ++c.count;
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(cells.size());
  for (const GroundCell& c : cells) out.push_back((c.sum / c.count).cast<float>());
  // The same columns whatever order the points came in.
  std::sort(out.begin(), out.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  return out;
}

std::vector<YawHypothesis> TerrainSearcher::Search(const std::vector<Eigen::Vector3f>& scene_ground,
                                                   const std::vector<Eigen::Vector3f>& model_ground,
                                                   int threads,
                                                   const std::function<bool()>& keep_going,
                                                   TerrainSearchStats* stats,
                                                   const std::vector<YawHypothesis>* probes,
                                                   const SearchWindow* window) const {
  TerrainSearchStats local_stats;
  if (stats == nullptr) stats = &local_stats;
  const TerrainParams& p = params_;
  if (!p.enabled) return {};
  const std::optional<SearchFrame> frame =
      MakeFrame(scene_ground, model_ground, p.cell, p.max_grid_side);
  if (!frame) return {};
  stats->cell = frame->cell;
  Raster a = frame->Blank(), b = frame->Blank();
  RenderSlopes(scene_ground, *frame, p.max_slope, Eigen::Matrix2f::Identity(),
               Eigen::Vector2f::Zero(), frame->s_origin, &a, &b);
  stats->scene_signal = Energy(a, b, frame->cell);
  // The correlation lives only inside this call, so the renderer may refer to its arguments.
  const SearchFrame& f = *frame;
  const double max_slope = p.max_slope;
  auto render = [&model_ground, &f, max_slope](
                    const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
                    const Eigen::Vector2f& origin, Raster* gx, Raster* gy) {
    RenderSlopes(model_ground, f, max_slope, R, shift, origin, gx, gy);
  };
  {
    Raster mx = frame->Blank(), my = frame->Blank();
    render(Eigen::Matrix2f::Identity(), -frame->m_centre, frame->m_origin, &mx, &my);
    stats->model_signal = Energy(mx, my, frame->cell);
  }
  if (std::min(stats->scene_signal, stats->model_signal) < p.min_signal) return {};
  const TwoChannelCorrelation correlation(*frame, a, b, render, TerrainPeaks(p));
  for (size_t k = 0; probes != nullptr && k < probes->size(); ++k) {
    stats->probe_scores.push_back(correlation.ScoreAt((*probes)[k]));
  }
  const int yaw_steps = YawStepsOf(p.yaw_step_deg);
  const std::vector<int> yaws = YawIndices(yaw_steps, window);
  stats->yaw_steps = static_cast<int>(yaws.size());
  bool stopped = false;
  const std::vector<Peak> peaks =
      correlation.Correlate(yaws, yaw_steps, window, threads, keep_going, &stopped);
  stats->stopped_early = stopped;
  return SelectHypotheses(peaks, correlation.frame(), yaw_steps, TerrainPeaks(p));
}

}  // namespace atlas::alignment
