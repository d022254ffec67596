#include "correlation_engine.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <unsupported/Eigen/FFT>

#include "column_sums.h"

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
  Fft2d(int nx, int ny)
      : nx_(nx), ny_(ny), stride_(ny + 4), row_(nx), block_in_(kBlock * stride_), block_out_(ny) {}

  void Forward(std::vector<Complex>& data) { Run(data, true); }
  void Inverse(std::vector<Complex>& data) { Run(data, false); }

 private:
  // Columns go through the FFT this many at a time: gathering them reads each row's cache line
  // once instead of once per column. Their copies lie stride_ apart, a little more than a column,
  // so that they do not all fall into the same cache set.
  static constexpr int kBlock = 8;

  void Run(std::vector<Complex>& data, bool forward) {
    for (int y = 0; y < ny_; ++y) {
      Complex* line = data.data() + static_cast<size_t>(y) * nx_;
      // A zero row stays zero (model images are zero outside the model's footprint).
      if (std::all_of(line, line + nx_, [](const Complex& c) { return c == Complex(0, 0); })) {
        continue;
      }
      Transform(row_.data(), line, nx_, forward);
      std::copy(row_.begin(), row_.end(), line);
    }
    for (int x0 = 0; x0 < nx_; x0 += kBlock) {
      const int width = std::min(kBlock, nx_ - x0);
      for (int y = 0; y < ny_; ++y) {
        const Complex* line = data.data() + static_cast<size_t>(y) * nx_ + x0;
        for (int b = 0; b < width; ++b) block_in_[static_cast<size_t>(b) * stride_ + y] = line[b];
      }
      for (int b = 0; b < width; ++b) {
        Complex* column = block_in_.data() + static_cast<size_t>(b) * stride_;
        Transform(block_out_.data(), column, ny_, forward);
        std::copy(block_out_.begin(), block_out_.end(), column);
      }
      for (int y = 0; y < ny_; ++y) {
        Complex* line = data.data() + static_cast<size_t>(y) * nx_ + x0;
        for (int b = 0; b < width; ++b) line[b] = block_in_[static_cast<size_t>(b) * stride_ + y];
      }
    }
  }

  void Transform(Complex* out, const Complex* in, int n, bool forward) {
    if (forward) {
      fft_.fwd(out, in, n);
    } else {
      fft_.inv(out, in, n);
    }
  }

  int nx_, ny_, stride_;
  Eigen::FFT<float> fft_;
  std::vector<Complex> row_, block_in_, block_out_;
};

std::vector<Complex> Spectrum(const Raster& r) {
  std::vector<Complex> out(r.v.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = Complex(r.v[i], 0.0f);
  Fft2d(r.nx, r.ny).Forward(out);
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
void PickPeaks(const SearchFrame& f, const PeakParams& p, const std::vector<float>& corr,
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
  YawCorrelator(const SearchFrame& f, const PeakParams& p, const std::vector<Complex>& spec_a,
                const std::vector<Complex>& spec_b, const ModelRenderer& render, int yaw_steps)
      : f_(f),
        p_(p),
        spec_a_(spec_a),
        spec_b_(spec_b),
        render_(render),
        yaw_steps_(yaw_steps),
        fft_(f.nx, f.ny),
        out_(f.size()),
        corr_(f.size()),
        model_a_(f.Blank()),
        model_b_(f.Blank()) {}

  // Correlations of yaw indices `yaws` (one or two) into peaks.
  void Run(const int* yaws, int count, const std::vector<char>& allowed, std::vector<Peak>* out) {
    for (int j = 0; j < count; ++j) ModelSpectrum(yaws[j], &z_[j]);
    // C = P conj(A) + Q conj(B), A and B the model channels' spectra unpacked from Z; two yaws
    // share one inverse FFT (their correlations are real: one goes to the imaginary part).
    for (int y = 0; y < f_.ny; ++y) {
      // The mirrored cell of (x, y) is ((nx - x) mod nx, (ny - y) mod ny).
      const size_t row = static_cast<size_t>(y) * f_.nx;
      const size_t mirror_row = static_cast<size_t>((f_.ny - y) % f_.ny) * f_.nx;
      for (int x = 0; x < f_.nx; ++x) {
        const size_t i = row + x, mi = mirror_row + (x == 0 ? 0 : f_.nx - x);
        Complex c[2] = {Complex(0, 0), Complex(0, 0)};
        for (int j = 0; j < count; ++j) {
          const Complex zk = z_[j][i], zm = std::conj(z_[j][mi]);
          const Complex a = 0.5f * (zk + zm);
          const Complex b = Complex(0.0f, -0.5f) * (zk - zm);
          c[j] = spec_a_[i] * std::conj(a) + spec_b_[i] * std::conj(b);
        }
        out_[i] = c[0] + Complex(0.0f, 1.0f) * c[1];
      }
    }
    fft_.Inverse(out_);
    const size_t n = f_.size();
    for (int j = 0; j < count; ++j) {
      for (size_t i = 0; i < n; ++i) corr_[i] = j == 0 ? out_[i].real() : out_[i].imag();
      PickPeaks(f_, p_, corr_, allowed, yaws[j], out);
    }
  }

 private:
  // One complex FFT carries both model channels (a real, b imaginary).
  void ModelSpectrum(int yaw_index, std::vector<Complex>* z) {
    const size_t n = f_.size();
    const double yaw = 2.0 * M_PI * yaw_index / yaw_steps_;
    const Eigen::Matrix2f R = Eigen::Rotation2D<float>(static_cast<float>(yaw)).toRotationMatrix();
    model_a_.v.assign(n, 0.0f);
    model_b_.v.assign(n, 0.0f);
    render_(R, -(R * f_.m_centre), f_.m_origin, &model_a_, &model_b_);
    z->resize(n);
    for (size_t i = 0; i < n; ++i) (*z)[i] = Complex(model_a_.v[i], model_b_.v[i]);
    fft_.Forward(*z);
  }

  const SearchFrame& f_;
  const PeakParams& p_;
  const std::vector<Complex>& spec_a_;
  const std::vector<Complex>& spec_b_;
  const ModelRenderer& render_;
  int yaw_steps_;
  Fft2d fft_;
  std::vector<Complex> z_[2], out_;
  std::vector<float> corr_;
  Raster model_a_, model_b_;
};

}  // namespace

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

std::optional<SearchFrame> MakeFrame(const std::vector<Eigen::Vector3f>& scene,
                                     const std::vector<Eigen::Vector3f>& model, double cell,
                                     int max_grid_side) {
  if (scene.empty() || model.empty()) return std::nullopt;
  SearchFrame f;
  Eigen::Vector2f s_min = Eigen::Vector2f::Constant(1e30f), s_max = -s_min;
  for (const auto& q : scene) {
    s_min = s_min.cwiseMin(q.head<2>());
    s_max = s_max.cwiseMax(q.head<2>());
  }
  for (const auto& q : model) f.m_centre += q.head<2>();
  f.m_centre /= static_cast<float>(model.size());
  float m_radius = 0;
  for (const auto& q : model) m_radius = std::max(m_radius, (q.head<2>() - f.m_centre).norm());
  const Eigen::Vector2f s_extent = s_max - s_min;
  f.cell = cell;
  const double needed = std::max(s_extent.x(), s_extent.y()) + 2.0 * m_radius;
  if (needed / f.cell + 4 > max_grid_side) f.cell = needed / (max_grid_side - 4);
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

int YawStepsOf(double step_deg) {
  return std::max(1, static_cast<int>(std::lround(360.0 / step_deg)));
}

bool SameHypothesis(const YawHypothesis& a, const YawHypothesis& b, const PeakParams& p) {
  return std::abs(std::remainder(a.yaw - b.yaw, 2.0 * M_PI)) < p.nms_yaw_deg * M_PI / 180.0 &&
         (a.translation - b.translation).norm() < p.nms_radius;
}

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

std::vector<YawHypothesis> SelectHypotheses(std::vector<Peak> peaks, const SearchFrame& f,
                                            int yaw_steps, const PeakParams& p) {
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) {
    return a.score != b.score ? a.score > b.score : a.yaw_index < b.yaw_index;
  });
  std::vector<YawHypothesis> out;
  for (const auto& pk : peaks) {
    if (static_cast<int>(out.size()) >= p.top_k) break;
    YawHypothesis h;
    h.yaw = 2.0 * M_PI * pk.yaw_index / yaw_steps;
    const Eigen::Matrix2d R = Eigen::Rotation2D<double>(h.yaw).toRotationMatrix();
    // Cell x of the model image lands on cell x + s of the scene image.
    h.translation = f.Landing(pk.sx, pk.sy) - R * f.m_centre.cast<double>();
    h.score = pk.score;
    const bool duplicate = std::any_of(
        out.begin(), out.end(), [&](const YawHypothesis& o) { return SameHypothesis(o, h, p); });
    if (!duplicate) out.push_back(h);
  }
  return out;
}

TwoChannelCorrelation::TwoChannelCorrelation(const SearchFrame& f, const Raster& scene_a,
                                             const Raster& scene_b, ModelRenderer render,
                                             const PeakParams& peaks)
    : frame_(f),
      render_(std::move(render)),
      peaks_(peaks),
      scene_a_(scene_a),
      scene_b_(scene_b),
      spec_a_(Spectrum(scene_a)),
      spec_b_(Spectrum(scene_b)) {}

double TwoChannelCorrelation::ScoreAt(const YawHypothesis& pose) const {
  const Eigen::Matrix2f R =
      Eigen::Rotation2D<float>(static_cast<float>(pose.yaw)).toRotationMatrix();
  Raster a = frame_.Blank(), b = frame_.Blank();
  render_(R, pose.translation.cast<float>(), frame_.s_origin, &a, &b);
  double score = 0;
  for (size_t i = 0; i < a.v.size(); ++i) {
    score += scene_a_.v[i] * a.v[i] + scene_b_.v[i] * b.v[i];
  }
  return score;
}

std::vector<Peak> TwoChannelCorrelation::Correlate(const std::vector<int>& yaws, int yaw_steps,
                                                   const SearchWindow* window, int threads,
                                                   const std::function<bool()>& keep_going,
                                                   bool* stopped) const {
  const std::vector<char> allowed = ShiftMask(frame_, window);
  const int pairs = (static_cast<int>(yaws.size()) + 1) / 2;
  std::vector<std::vector<Peak>> peaks_of_pair(pairs);
  std::atomic<bool> stop{false};
#pragma omp parallel num_threads(std::max(1, threads))
  {
    YawCorrelator correlator(frame_, peaks_, spec_a_, spec_b_, render_, yaw_steps);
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

}  // namespace atlas::alignment
