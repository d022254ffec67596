#include "yaw_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <optional>
#include <unsupported/Eigen/FFT>

#include "map_cloud.h"

namespace atlas::alignment {
namespace {

using Complex = std::complex<float>;

// Smallest size >= n whose prime factors are 2, 3 and 5 (fast for kissfft).
int NiceSize(int n) {
  for (int m = std::max(n, 2);; ++m) {
    int k = m;
    for (int f : {2, 3, 5}) {
      while (k % f == 0) k /= f;
    }
    if (k == 1) return m;
  }
}

// 2D FFT by rows then columns; data is row-major, index iy * nx + ix. Not thread-safe: one per
// thread.
class Fft2d {
 public:
  Fft2d(int nx, int ny) : nx_(nx), ny_(ny), row_(std::max(nx, ny)), col_in_(ny), col_out_(ny) {}

  void Forward(std::vector<Complex>& data) { Run(data, true); }
  void Inverse(std::vector<Complex>& data) { Run(data, false); }

 private:
  void Run(std::vector<Complex>& data, bool forward) {
    for (int y = 0; y < ny_; ++y) {
      Complex* line = data.data() + static_cast<size_t>(y) * nx_;
      if (forward) {
        fft_.fwd(row_.data(), line, nx_);
      } else {
        fft_.inv(row_.data(), line, nx_);
      }
      std::copy(row_.begin(), row_.begin() + nx_, line);
    }
    for (int x = 0; x < nx_; ++x) {
      for (int y = 0; y < ny_; ++y) col_in_[y] = data[static_cast<size_t>(y) * nx_ + x];
      if (forward) {
        fft_.fwd(col_out_.data(), col_in_.data(), ny_);
      } else {
        fft_.inv(col_out_.data(), col_in_.data(), ny_);
      }
      for (int y = 0; y < ny_; ++y) data[static_cast<size_t>(y) * nx_ + x] = col_out_[y];
    }
  }

  int nx_, ny_;
  Eigen::FFT<float> fft_;
  std::vector<Complex> row_, col_in_, col_out_;
};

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

struct Raster {
  int nx = 0, ny = 0;
  std::vector<float> v;
  float& at(int x, int y) { return v[static_cast<size_t>(y) * nx + x]; }
  float at(int x, int y) const { return v[static_cast<size_t>(y) * nx + x]; }
};

// Sums column weights into cells; `origin` is the lower corner of cell (0, 0).
void Splat(const std::vector<Column>& cols, const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
           const Eigen::Vector2f& origin, float cell, Raster* r) {
  for (const auto& c : cols) {
    const Eigen::Vector2f q = R * c.xy + shift - origin;
    const int x = static_cast<int>(std::floor(q.x() / cell));
    const int y = static_cast<int>(std::floor(q.y() / cell));
    if (x < 0 || y < 0 || x >= r->nx || y >= r->ny) continue;
    r->at(x, y) += c.weight;
  }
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

struct Peak {
  int yaw_index;
  double sx, sy;  // sub-cell shift, cells (may be negative)
  double score;
};

// Where the images of one search live: the cell, the FFT size, the image origins.
struct SearchFrame {
  double cell = 0.0;
  Eigen::Vector2f m_centre = Eigen::Vector2f::Zero();  // the model's xy centre
  int ws_x = 0, ws_y = 0;                              // scene image size, cells
  int wm = 0;                                          // model image side, cells
  int nx = 0, ny = 0;                                  // FFT size
  Eigen::Vector2f s_origin, m_origin;                  // lower corners of cell (0, 0)
  size_t size() const { return static_cast<size_t>(nx) * ny; }
  // Where the model's centre lands for a correlation peak at (sx, sy) cells, for every yaw.
  Eigen::Vector2d Landing(double sx, double sy) const {
    return (s_origin - m_origin).cast<double>() + cell * Eigen::Vector2d(sx, sy);
  }
};

// Extents decide the cell: the FFT side must hold the scene plus the rotated model.
std::optional<SearchFrame> MakeFrame(const LeveledMap& scene, const LeveledMap& model,
                                     const CorrelationParams& p) {
  if (scene.points->empty() || model.points->empty()) return std::nullopt;
  SearchFrame f;
  Eigen::Vector2f s_min = Eigen::Vector2f::Constant(1e30f), s_max = -s_min;
  for (const auto& q : *scene.points) {
    s_min = s_min.cwiseMin(q.head<2>());
    s_max = s_max.cwiseMax(q.head<2>());
  }
  for (const auto& q : *model.points) f.m_centre += q.head<2>();
  f.m_centre /= static_cast<float>(model.points->size());
  float m_radius = 0;
  for (const auto& q : *model.points)
    m_radius = std::max(m_radius, (q.head<2>() - f.m_centre).norm());
  const Eigen::Vector2f s_extent = s_max - s_min;
  f.cell = p.cell;
  const double needed = std::max(s_extent.x(), s_extent.y()) + 2.0 * m_radius;
  if (needed / f.cell + 4 > p.max_grid_side) f.cell = needed / (p.max_grid_side - 4);
  f.ws_x = static_cast<int>(std::ceil(s_extent.x() / f.cell)) + 2;
  f.ws_y = static_cast<int>(std::ceil(s_extent.y() / f.cell)) + 2;
  f.wm = static_cast<int>(std::ceil(2.0 * m_radius / f.cell)) + 2;
  f.nx = NiceSize(f.ws_x + f.wm);
  f.ny = NiceSize(f.ws_y + f.wm);
  const float fcell = static_cast<float>(f.cell);
  f.s_origin = s_min - Eigen::Vector2f::Constant(fcell);
  f.m_origin = -Eigen::Vector2f::Constant(0.5f * f.wm * fcell);
  return f;
}

// The scene's two spectra: P = F(S_wall - a S_free), Q = F(-b S_wall). With `probes`, the
// given poses are scored directly on the same images first.
void SceneSpectra(const SearchFrame& f, const std::vector<Column>& walls,
                  const std::vector<Column>& frees, const std::vector<Column>& m_walls,
                  const std::vector<Column>& m_frees, const CorrelationParams& p,
                  const std::vector<YawHypothesis>* probes, YawSearchStats* stats,
                  std::vector<Complex>* spec_p, std::vector<Complex>* spec_q) {
  const size_t n = f.size();
  const float fcell = static_cast<float>(f.cell);
  Raster s_wall{f.nx, f.ny, std::vector<float>(n, 0.0f)};
  Raster s_free = s_wall;
  Splat(walls, Eigen::Matrix2f::Identity(), Eigen::Vector2f::Zero(), f.s_origin, fcell, &s_wall);
  Splat(frees, Eigen::Matrix2f::Identity(), Eigen::Vector2f::Zero(), f.s_origin, fcell, &s_free);
  Finish(p, &s_wall, &s_free);
  Blur(&s_wall);
  spec_p->resize(n);
  spec_q->resize(n);
  for (size_t i = 0; i < n; ++i) {
    (*spec_p)[i] = Complex(s_wall.v[i] - static_cast<float>(p.free_penalty) * s_free.v[i], 0.0f);
    (*spec_q)[i] = Complex(-static_cast<float>(p.reverse_free_penalty) * s_wall.v[i], 0.0f);
  }
  for (size_t k = 0; probes != nullptr && k < probes->size(); ++k) {
    const YawHypothesis& h = (*probes)[k];
    const Eigen::Matrix2f R =
        Eigen::Rotation2D<float>(static_cast<float>(h.yaw)).toRotationMatrix();
    Raster m_wall{f.nx, f.ny, std::vector<float>(n, 0.0f)}, m_free = m_wall;
    Splat(m_walls, R, h.translation.cast<float>(), f.s_origin, fcell, &m_wall);
    Splat(m_frees, R, h.translation.cast<float>(), f.s_origin, fcell, &m_free);
    Finish(p, &m_wall, &m_free);
    double score = 0;
    for (size_t i = 0; i < n; ++i) {
      score += (*spec_p)[i].real() * m_wall.v[i] + (*spec_q)[i].real() * m_free.v[i];
    }
    stats->probe_scores.push_back(score);
  }
  Fft2d fft(f.nx, f.ny);
  fft.Forward(*spec_p);
  fft.Forward(*spec_q);
}

// The yaw steps to search: the full circle, or those within the window (plus half a step).
std::vector<int> YawIndices(int yaw_steps, const SearchWindow* window) {
  std::vector<int> out;
  for (int k = 0; k < yaw_steps; ++k) {
    const double yaw = 2.0 * M_PI * k / yaw_steps;
    if (window != nullptr && std::abs(std::remainder(yaw - window->yaw, 2.0 * M_PI)) >
                                 window->max_yaw + M_PI / yaw_steps) {
      continue;
    }
    out.push_back(k);
  }
  return out;
}

// Cells whose peak would put the model's centre outside the window (all allowed without one).
std::vector<char> ShiftMask(const SearchFrame& f, const SearchWindow* window) {
  std::vector<char> allowed(f.size(), 1);
  if (window == nullptr) return allowed;
  const double reach = window->max_distance + f.cell;
  for (int y = 0; y < f.ny; ++y) {
    for (int x = 0; x < f.nx; ++x) {
      const int sx = x >= f.ws_x ? x - f.nx : x, sy = y >= f.ws_y ? y - f.ny : y;
      const bool inside = (f.Landing(sx, sy) - window->centre_xy).norm() <= reach;
      allowed[static_cast<size_t>(y) * f.nx + x] = inside ? 1 : 0;
    }
  }
  return allowed;
}

// The best peaks_per_yaw local maxima of one yaw's correlation, with sub-cell refinement.
void PickPeaks(const SearchFrame& f, const CorrelationParams& p, const std::vector<float>& corr,
               const std::vector<char>& allowed, int yaw_index, std::vector<Peak>* out) {
  const int nx = f.nx, ny = f.ny;
  const int nms_cells = std::max(1, static_cast<int>(std::ceil(p.nms_radius / f.cell)));
  std::vector<float> work = corr;
  for (size_t i = 0; i < work.size(); ++i) {
    if (!allowed[i]) work[i] = -1e30f;
  }
  auto value = [&](int x, int y) {
    return corr[static_cast<size_t>((y + ny) % ny) * nx + static_cast<size_t>((x + nx) % nx)];
  };
  auto vertex = [](float l, float c0, float r) {
    const float d = l - 2 * c0 + r;
    return d < 0 ? std::clamp(0.5f * (l - r) / d, -0.5f, 0.5f) : 0.0f;
  };
  for (int k = 0; k < p.peaks_per_yaw; ++k) {
    const auto best = std::max_element(work.begin(), work.end());
    if (*best <= 0.0f) break;
    const size_t bi = static_cast<size_t>(best - work.begin());
    const int bx = static_cast<int>(bi % nx), by = static_cast<int>(bi / nx);
    // Parabolic sub-cell refinement on the unsuppressed correlation.
    double sx = bx + vertex(value(bx - 1, by), *best, value(bx + 1, by));
    double sy = by + vertex(value(bx, by - 1), *best, value(bx, by + 1));
    if (bx >= f.ws_x) sx -= nx;  // wrapped: a negative shift
    if (by >= f.ws_y) sy -= ny;
    out->push_back({yaw_index, sx, sy, *best});
    for (int dy = -nms_cells; dy <= nms_cells; ++dy) {
      for (int dx = -nms_cells; dx <= nms_cells; ++dx) {
        work[static_cast<size_t>((by + dy + ny) % ny) * nx +
             static_cast<size_t>((bx + dx + nx) % nx)] = -1e30f;
      }
    }
  }
}

// Correlates the model, turned to each listed yaw, with the scene; two yaws per inverse FFT.
// Per thread: its FFT plan and buffers.
class YawCorrelator {
 public:
  YawCorrelator(const SearchFrame& f, const CorrelationParams& p,
                const std::vector<Complex>& spec_p, const std::vector<Complex>& spec_q,
                const std::vector<Column>& m_walls, const std::vector<Column>& m_frees,
                int yaw_steps)
      : f_(f),
        p_(p),
        spec_p_(spec_p),
        spec_q_(spec_q),
        m_walls_(m_walls),
        m_frees_(m_frees),
        yaw_steps_(yaw_steps),
        fft_(f.nx, f.ny),
        out_(f.size()),
        corr_(f.size()),
        m_wall_{f.nx, f.ny, {}},
        m_free_{f.nx, f.ny, {}} {}

  // Correlations of yaw indices `yaws` (one or two) into peaks.
  void Run(const int* yaws, int count, const std::vector<char>& allowed, std::vector<Peak>* out) {
    for (int j = 0; j < count; ++j) ModelSpectrum(yaws[j], &z_[j]);
    // C = P conj(A) + Q conj(B), A = F(M_wall), B = F(M_free) unpacked from Z; two yaws share
    // one inverse FFT (their correlations are real: one goes to the imaginary part).
    const size_t n = f_.size();
    for (size_t i = 0; i < n; ++i) {
      const size_t mi = Mirror(i);
      Complex c[2] = {Complex(0, 0), Complex(0, 0)};
      for (int j = 0; j < count; ++j) {
        const Complex zk = z_[j][i], zm = std::conj(z_[j][mi]);
        const Complex a = 0.5f * (zk + zm);
        const Complex b = Complex(0.0f, -0.5f) * (zk - zm);
        c[j] = spec_p_[i] * std::conj(a) + spec_q_[i] * std::conj(b);
      }
      out_[i] = c[0] + Complex(0.0f, 1.0f) * c[1];
    }
    fft_.Inverse(out_);
    for (int j = 0; j < count; ++j) {
      for (size_t i = 0; i < n; ++i) corr_[i] = j == 0 ? out_[i].real() : out_[i].imag();
      PickPeaks(f_, p_, corr_, allowed, yaws[j], out);
    }
  }

 private:
  // One complex FFT carries the wall (real) and free (imaginary) model images.
  void ModelSpectrum(int yaw_index, std::vector<Complex>* z) {
    const size_t n = f_.size();
    const double yaw = 2.0 * M_PI * yaw_index / yaw_steps_;
    const Eigen::Matrix2f R = Eigen::Rotation2D<float>(static_cast<float>(yaw)).toRotationMatrix();
    const Eigen::Vector2f shift = -(R * f_.m_centre);
    const float fcell = static_cast<float>(f_.cell);
    m_wall_.v.assign(n, 0.0f);
    m_free_.v.assign(n, 0.0f);
    Splat(m_walls_, R, shift, f_.m_origin, fcell, &m_wall_);
    Splat(m_frees_, R, shift, f_.m_origin, fcell, &m_free_);
    Finish(p_, &m_wall_, &m_free_);
    z->resize(n);
    for (size_t i = 0; i < n; ++i) (*z)[i] = Complex(m_wall_.v[i], m_free_.v[i]);
    fft_.Forward(*z);
  }

  // Negative index k -> (-k) mod n, per axis.
  size_t Mirror(size_t i) const {
    const int x = static_cast<int>(i % f_.nx), y = static_cast<int>(i / f_.nx);
    return static_cast<size_t>((f_.ny - y) % f_.ny) * f_.nx +
           static_cast<size_t>((f_.nx - x) % f_.nx);
  }

  const SearchFrame& f_;
  const CorrelationParams& p_;
  const std::vector<Complex>& spec_p_;
  const std::vector<Complex>& spec_q_;
  const std::vector<Column>& m_walls_;
  const std::vector<Column>& m_frees_;
  int yaw_steps_;
  Fft2d fft_;
  std::vector<Complex> z_[2], out_;
  std::vector<float> corr_;
  Raster m_wall_, m_free_;
};

// The best peaks over all yaws as hypotheses, distinct by nms_radius / nms_yaw_deg.
std::vector<YawHypothesis> SelectHypotheses(std::vector<Peak> peaks, const SearchFrame& f,
                                            int yaw_steps, const CorrelationParams& p) {
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) {
    return a.score != b.score ? a.score > b.score : a.yaw_index < b.yaw_index;
  });
  std::vector<YawHypothesis> out;
  const double nms_yaw = p.nms_yaw_deg * M_PI / 180.0;
  for (const auto& pk : peaks) {
    if (static_cast<int>(out.size()) >= p.top_k) break;
    YawHypothesis h;
    h.yaw = 2.0 * M_PI * pk.yaw_index / yaw_steps;
    const Eigen::Matrix2d R = Eigen::Rotation2D<double>(h.yaw).toRotationMatrix();
    // Cell x of the model image lands on cell x + s of the scene image.
    h.translation = f.Landing(pk.sx, pk.sy) - R * f.m_centre.cast<double>();
    h.score = pk.score;
    bool duplicate = false;
    for (const auto& o : out) {
      const double dyaw = std::abs(std::remainder(o.yaw - h.yaw, 2.0 * M_PI));
      if (dyaw < nms_yaw && (o.translation - h.translation).norm() < p.nms_radius) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) out.push_back(h);
  }
  return out;
}

// One resolution of the search: the images and the scene's spectra are built once, then any
// list of yaws is correlated against them.
class CorrelationPass {
 public:
  static std::optional<CorrelationPass> Make(const LeveledMap& scene, const LeveledMap& model,
                                             const CorrelationParams& p,
                                             const std::vector<YawHypothesis>* probes,
                                             YawSearchStats* stats) {
    std::optional<SearchFrame> frame = MakeFrame(scene, model, p);
    if (!frame) return std::nullopt;
    CorrelationPass pass(*frame, p);
    std::vector<Column> s_walls, s_frees;
    WallAndFreeColumns(scene, p, frame->cell, &s_walls, &s_frees);
    WallAndFreeColumns(model, p, frame->cell, &pass.m_walls_, &pass.m_frees_);
    if (s_walls.empty() || pass.m_walls_.empty()) return std::nullopt;
    // Model free columns beyond its occupied radius fall off the model image: no model wall
    // is near them to be told apart anyway.
    SceneSpectra(pass.frame_, s_walls, s_frees, pass.m_walls_, pass.m_frees_, p, probes, stats,
                 &pass.spec_p_, &pass.spec_q_);
    return pass;
  }

  const SearchFrame& frame() const { return frame_; }

  // Peaks of the listed yaw indices (of yaw_steps over the circle); *stopped when keep_going
  // said so before every yaw was done.
  std::vector<Peak> Correlate(const std::vector<int>& yaws, int yaw_steps,
                              const SearchWindow* window, int threads,
                              const std::function<bool()>& keep_going, bool* stopped) const {
    const std::vector<char> allowed = ShiftMask(frame_, window);
    const int pairs = (static_cast<int>(yaws.size()) + 1) / 2;
    std::vector<std::vector<Peak>> peaks_of_pair(pairs);
    std::atomic<bool> stop{false};
#pragma omp parallel num_threads(std::max(1, threads))
    {
      YawCorrelator correlator(frame_, p_, spec_p_, spec_q_, m_walls_, m_frees_, yaw_steps);
#pragma omp for schedule(dynamic, 1)
      for (int pair = 0; pair < pairs; ++pair) {
        if (stop.load() || !keep_going()) {
          stop = true;
          continue;
        }
        const int count = std::min(2, static_cast<int>(yaws.size()) - 2 * pair);
        correlator.Run(&yaws[2 * pair], count, allowed, &peaks_of_pair[pair]);
      }
    }
    *stopped = stop.load();
    std::vector<Peak> peaks;
    for (const auto& v : peaks_of_pair) peaks.insert(peaks.end(), v.begin(), v.end());
    return peaks;
  }

 private:
  CorrelationPass(const SearchFrame& frame, const CorrelationParams& p) : frame_(frame), p_(p) {}

  SearchFrame frame_;
  CorrelationParams p_;
  std::vector<Column> m_walls_, m_frees_;
  std::vector<Complex> spec_p_, spec_q_;
};

int YawStepsOf(double step_deg) {
  return std::max(1, static_cast<int>(std::lround(360.0 / step_deg)));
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
  YawSearchStats ignored;
  const std::optional<CorrelationPass> pass =
      CorrelationPass::Make(scene, model, coarse, nullptr, &ignored);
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
  const std::optional<CorrelationPass> fine = CorrelationPass::Make(scene, model, p, probes, stats);
  if (!fine) return {};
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
  return SelectHypotheses(peaks, fine->frame(), yaw_steps, p);
}

}  // namespace atlas::alignment
