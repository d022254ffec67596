#include "yaw_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "map_cloud.h"

namespace atlas::alignment {
namespace {

void WallAndFreeColumns(const LeveledMap& map, const CorrelationParams& p, double cell,
                        std::vector<Column>* walls, std::vector<Column>* frees) {
  std::vector<Column> raw;
  const auto& points = *map.points;
  const auto& normals = *map.normals;
  // A wall point stands for point_cell^2 of surface; spread over a cell edge, that is this much
  // wall height in its column.
  const float wall_w = static_cast<float>(map.point_cell * map.point_cell / cell);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& n = normals[i];
    if (n.squaredNorm() < 0.5f || std::abs(n.z()) >= p.wall_normal_max_z) continue;
    raw.push_back({points[i].head<2>(), wall_w});
  }
  *walls = Aggregate(raw, cell / 2);
  raw.clear();
  const double fc = map.free_sample_cell;
  const float free_w = static_cast<float>(fc * fc * fc / (cell * cell));
  if (map.free_columns != nullptr) {
    for (const auto& q : *map.free_columns) raw.push_back({q.head<2>(), free_w * q.z()});
  }
  *frees = Aggregate(raw, cell / 2);
}

// Wall heights capped; free heights as a share of free_height_cap, scaled to the wall cap, and
// zero within one cell of a wall (tolerance of one cell for the wall position).
void Finish(const CorrelationParams& p, Raster* wall, Raster* free) {
  const float cap = static_cast<float>(p.wall_height_cap);
  for (auto& v : wall->v) v = std::min(v, cap);
  for (int y = 0; y < free->ny; ++y) {
    for (int x = 0; x < free->nx; ++x) {
      float& f = free->at(x, y);
      if (f <= 0) continue;
      bool near_wall = false;
      for (int dy = -1; dy <= 1 && !near_wall; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= wall->nx || yy >= wall->ny) continue;
          if (wall->at(xx, yy) > 0) {
            near_wall = true;
            break;
          }
        }
      }
      f = near_wall ? 0.0f : cap * std::min(1.0f, f / static_cast<float>(p.free_height_cap));
    }
  }
}

// Mass-preserving [1/4 1/2 1/4] blur in x and y: a wall one cell off still correlates.
void Blur(Raster* r) {
  Raster tmp = *r;
  for (int y = 0; y < r->ny; ++y) {
    for (int x = 0; x < r->nx; ++x) {
      float s = 0.5f * r->at(x, y);
      if (x > 0) s += 0.25f * r->at(x - 1, y);
      if (x + 1 < r->nx) s += 0.25f * r->at(x + 1, y);
      tmp.at(x, y) = s;
    }
  }
  for (int y = 0; y < r->ny; ++y) {
    for (int x = 0; x < r->nx; ++x) {
      float s = 0.5f * tmp.at(x, y);
      if (y > 0) s += 0.25f * tmp.at(x, y - 1);
      if (y + 1 < r->ny) s += 0.25f * tmp.at(x, y + 1);
      r->at(x, y) = s;
    }
  }
}

// The wall search's channels. Scene: A = S_wall - a S_free, B = -b S_wall; model: A = M_wall,
// B = M_free. Their correlation is the score of the header.
class WallImages {
 public:
  WallImages(const LeveledMap& scene, const LeveledMap& model, const CorrelationParams& p,
             double cell)
      : p_(p), cell_(static_cast<float>(cell)) {
    WallAndFreeColumns(scene, p, cell, &s_walls_, &s_frees_);
    WallAndFreeColumns(model, p, cell, &m_walls_, &m_frees_);
  }
  bool empty() const { return s_walls_.empty() || m_walls_.empty(); }

  void Scene(const SearchFrame& f, Raster* a, Raster* b) const {
    Raster s_wall = f.Blank(), s_free = f.Blank();
    Splat(s_walls_, Eigen::Matrix2f::Identity(), Eigen::Vector2f::Zero(), f.s_origin, cell_,
          &s_wall);
    Splat(s_frees_, Eigen::Matrix2f::Identity(), Eigen::Vector2f::Zero(), f.s_origin, cell_,
          &s_free);
    Finish(p_, &s_wall, &s_free);
    Blur(&s_wall);
    *a = f.Blank();
    *b = f.Blank();
    for (size_t i = 0; i < a->v.size(); ++i) {
      a->v[i] = s_wall.v[i] - static_cast<float>(p_.free_penalty) * s_free.v[i];
      b->v[i] = -static_cast<float>(p_.reverse_free_penalty) * s_wall.v[i];
    }
  }

  // Model free columns beyond its occupied radius fall off the model image: no model wall is
  // near them to be told apart anyway.
  void Model(const Eigen::Matrix2f& R, const Eigen::Vector2f& shift, const Eigen::Vector2f& origin,
             Raster* wall, Raster* free) const {
    Splat(m_walls_, R, shift, origin, cell_, wall);
    Splat(m_frees_, R, shift, origin, cell_, free);
    Finish(p_, wall, free);
  }

 private:
  CorrelationParams p_;
  float cell_;
  std::vector<Column> s_walls_, s_frees_, m_walls_, m_frees_;
};

PeakParams PeaksOf(const CorrelationParams& p) {
  return PeakParams{p.peaks_per_yaw, p.nms_radius, p.nms_yaw_deg, p.top_k};
}

// One resolution of the wall search: images and the scene's spectra built once, then any list
// of yaws correlated against them.
std::optional<TwoChannelCorrelation> WallCorrelation(const LeveledMap& scene,
                                                     const LeveledMap& model,
                                                     const CorrelationParams& p) {
  const std::optional<SearchFrame> frame =
      MakeFrame(*scene.points, *model.points, p.cell, p.max_grid_side);
  if (!frame) return std::nullopt;
  auto images = std::make_shared<const WallImages>(scene, model, p, frame->cell);
  if (images->empty()) return std::nullopt;
  Raster a, b;
  images->Scene(*frame, &a, &b);
  auto render = [images](const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
                         const Eigen::Vector2f& origin, Raster* wall,
                         Raster* free) { images->Model(R, shift, origin, wall, free); };
  return TwoChannelCorrelation(*frame, a, b, render, PeaksOf(p));
}

// The coarse pass: every yaw on images `coarse_factor` times coarser and a coarser yaw step;
// the fine yaws that cover the best `refine_yaws` coarse yaws are returned (sorted). Empty when
// no coarse pass is worth it or possible; *stopped when the time ran out.
std::vector<int> CoarseToFineYaws(const LeveledMap& scene, const LeveledMap& model,
                                  const CorrelationParams& p, const SearchFrame& fine,
                                  int fine_steps, const std::vector<int>& fine_yaws,
                                  const SearchWindow* window, int threads,
                                  const std::function<bool()>& keep_going, YawSearchStats* stats,
                                  bool* stopped) {
  *stopped = false;
  // Small images are cheap at full resolution, and a room's walls blur together when coarser.
  if (p.coarse_factor <= 1 || fine_yaws.size() <= 3 * static_cast<size_t>(p.refine_yaws) ||
      fine.size() < static_cast<size_t>(p.coarse_min_cells)) {
    return {};
  }
  CorrelationParams coarse = p;
  coarse.cell = p.cell * p.coarse_factor;
  coarse.max_grid_side = std::max(64, p.max_grid_side / p.coarse_factor);
  coarse.peaks_per_yaw = 1;
  const std::optional<TwoChannelCorrelation> pass = WallCorrelation(scene, model, coarse);
  if (!pass) return {};
  const int coarse_steps = YawStepsOf(p.coarse_yaw_step_deg);
  const std::vector<int> coarse_yaws = YawIndices(coarse_steps, window);
  stats->coarse_yaw_steps = static_cast<int>(coarse_yaws.size());
  const std::vector<Peak> peaks =
      pass->Correlate(coarse_yaws, coarse_steps, window, threads, keep_going, stopped);
  if (*stopped) return {};
  std::vector<double> best(coarse_steps, -1e300);
  for (const Peak& pk : peaks) best[pk.yaw_index] = std::max(best[pk.yaw_index], pk.score);
  std::vector<int> order(coarse_steps);
  for (int k = 0; k < coarse_steps; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return best[a] > best[b]; });
  std::vector<char> take(fine_steps, 0);
  const double half = 0.5 * 2.0 * M_PI / coarse_steps, fine_step = 2.0 * M_PI / fine_steps;
  for (int i = 0; i < std::min(p.refine_yaws, coarse_steps) && best[order[i]] > 0; ++i) {
    const double yaw = 2.0 * M_PI * order[i] / coarse_steps;
    for (int k = static_cast<int>(std::ceil((yaw - half) / fine_step - 1e-9));
         k <= static_cast<int>(std::floor((yaw + half) / fine_step + 1e-9)); ++k) {
      take[((k % fine_steps) + fine_steps) % fine_steps] = 1;
    }
  }
  std::vector<int> out;
  for (int k : fine_yaws) {
    if (take[k]) out.push_back(k);
  }
  return out;
}

}  // namespace

void FreeColumnBuilder::Add(const Eigen::Matrix3f& R, const FreeRun& run) {
  if (run.count == 1) {  // most leaves of an indoor map
    Add(R * run.first);
    return;
  }
  const Eigen::Vector2f first = (R * run.first).head<2>();
  const Eigen::Vector2f last = (R * run.Sample(run.count - 1)).head<2>();
  // A column is convex: a segment whose ends are in it lies in it, and its samples' weighted
  // sum is their count at the segment's midpoint.
  if (sums_.SameCell(first, last)) {
    sums_.Add(0.5f * (first + last), static_cast<float>(run.count));
    return;
  }
  for (int k = 0; k < run.count; ++k) Add(R * run.Sample(k));
}

std::vector<Eigen::Vector3f> FreeColumnBuilder::Columns() const {
  std::vector<Eigen::Vector3f> out;
  for (const Column& c : sums_.Columns()) out.emplace_back(c.xy.x(), c.xy.y(), c.weight);
  return out;
}

std::vector<Eigen::Vector3f> FreeColumns(const std::vector<Eigen::Vector3f>& samples,
                                         double sample_cell) {
  FreeColumnBuilder builder(sample_cell);
  for (const auto& q : samples) builder.Add(q);
  return builder.Columns();
}

std::vector<YawHypothesis> YawSearcher::Search(const LeveledMap& scene, const LeveledMap& model,
                                               int threads, const std::function<bool()>& keep_going,
                                               YawSearchStats* stats,
                                               const std::vector<YawHypothesis>* probes,
                                               const SearchWindow* window) const {
  YawSearchStats local_stats;
  if (stats == nullptr) stats = &local_stats;
  const CorrelationParams& p = params_;
  const std::optional<TwoChannelCorrelation> fine = WallCorrelation(scene, model, p);
  if (!fine) return {};
  for (size_t k = 0; probes != nullptr && k < probes->size(); ++k) {
    stats->probe_scores.push_back(fine->ScoreAt((*probes)[k]));
  }
  stats->cell = fine->frame().cell;
  stats->grid_x = fine->frame().nx;
  stats->grid_y = fine->frame().ny;
  const int yaw_steps = YawStepsOf(p.yaw_step_deg);
  std::vector<int> yaws = YawIndices(yaw_steps, window);
  bool stopped = false;
  std::vector<int> refined = CoarseToFineYaws(scene, model, p, fine->frame(), yaw_steps, yaws,
                                              window, threads, keep_going, stats, &stopped);
  if (stopped) {
    stats->stopped_early = true;
    return {};
  }
  if (!refined.empty()) yaws = std::move(refined);
  stats->yaw_steps = stats->coarse_yaw_steps + static_cast<int>(yaws.size());
  const std::vector<Peak> peaks =
      fine->Correlate(yaws, yaw_steps, window, threads, keep_going, &stopped);
  stats->stopped_early = stopped;
  return SelectHypotheses(peaks, fine->frame(), yaw_steps, PeaksOf(p));
}

}  // namespace atlas::alignment
