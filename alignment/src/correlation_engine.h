// FFT correlation of two-channel images over yaw and x-y shift: the engine under the wall search
// (yaw_search.h) and the terrain search (terrain_search.h). The scene's channels are transformed
// once; for each yaw the model's channels are rendered turned by that yaw, and
//
//   score(yaw, s) = sum_x  A_scene(x + s) A_model(x)  +  B_scene(x + s) B_model(x)
//
// comes out for every shift s at once. Each search says what its channels hold.
//
// Thread safety: TwoChannelCorrelation is immutable after construction; Correlate() may be
// called concurrently if the renderer allows it (the searches' renderers only read).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "column_sums.h"

namespace atlas::alignment {

// p_scene_xy = Rz(yaw) * p_model_xy + translation (leveled frames; z comes later).
struct YawHypothesis {
  double yaw = 0.0;                                       // radians
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();  // metres
  double score = 0.0;                                     // correlation score (relative only)
};

// Restricts the search around a prior (leveled frames): only yaws within max_yaw of `yaw`, and
// only shifts that put the model's xy centre within max_distance of centre_xy.
struct SearchWindow {
  double yaw = 0.0;                                     // radians
  double max_yaw = M_PI;                                // radians
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  // metres, scene leveled frame
  double max_distance = 1e30;                           // metres
};

// One channel image, row-major (index y * nx + x).
struct Raster {
  int nx = 0, ny = 0;
  std::vector<float> v;
  float& at(int x, int y) { return v[static_cast<size_t>(y) * nx + x]; }
  float at(int x, int y) const { return v[static_cast<size_t>(y) * nx + x]; }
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
  Raster Blank() const { return Raster{nx, ny, std::vector<float>(size(), 0.0f)}; }
  // Where the model's centre lands for a correlation peak at (sx, sy) cells, for every yaw.
  Eigen::Vector2d Landing(double sx, double sy) const {
    return (s_origin - m_origin).cast<double>() + cell * Eigen::Vector2d(sx, sy);
  }
};

// The frame for scene and model points (only x, y are read): the FFT side must hold the scene
// plus the model turned any way, so `cell` grows when that would exceed max_grid_side.
std::optional<SearchFrame> MakeFrame(const std::vector<Eigen::Vector3f>& scene,
                                     const std::vector<Eigen::Vector3f>& model, double cell,
                                     int max_grid_side);

// One local maximum of one yaw's correlation.
struct Peak {
  int yaw_index;
  double sx, sy;  // sub-cell shift, cells (may be negative)
  double score;
};

struct PeakParams {
  int peaks_per_yaw = 3;     // local maxima kept per yaw step
  double nms_radius = 1.0;   // metres; peaks closer than this (and nms_yaw_deg) are one
  double nms_yaw_deg = 5.0;  // degrees
  int top_k = 20;            // hypotheses selected
};

int YawStepsOf(double step_deg);
// Two hypotheses closer than nms_yaw_deg and nms_radius: one.
bool SameHypothesis(const YawHypothesis& a, const YawHypothesis& b, const PeakParams& p);
// The yaw steps to search: the full circle, or those within the window (plus half a step).
std::vector<int> YawIndices(int yaw_steps, const SearchWindow* window);
// The best peaks over all yaws as hypotheses, distinct by nms_radius / nms_yaw_deg.
std::vector<YawHypothesis> SelectHypotheses(std::vector<Peak> peaks, const SearchFrame& f,
                                            int yaw_steps, const PeakParams& p);

// Sums column weights into cells of `r`: column xy goes to R xy + shift, and `origin` is the
// lower corner of cell (0, 0).
void Splat(const std::vector<Column>& cols, const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
           const Eigen::Vector2f& origin, float cell, Raster* r);

// Draws the model's two channels: points p go to R p + shift, in images whose cell (0, 0) has
// its lower corner at `origin` (cleared rasters of the frame's size are given).
using ModelRenderer = std::function<void(const Eigen::Matrix2f& R, const Eigen::Vector2f& shift,
                                         const Eigen::Vector2f& origin, Raster* a, Raster* b)>;

class TwoChannelCorrelation {
 public:
  // `scene_a`, `scene_b`: the scene's channels on frame `f`.
  TwoChannelCorrelation(const SearchFrame& f, const Raster& scene_a, const Raster& scene_b,
                        ModelRenderer render, const PeakParams& peaks);

  const SearchFrame& frame() const { return frame_; }
  // The score of one pose computed directly (to compare a known pose with the peaks).
  double ScoreAt(const YawHypothesis& pose) const;

  // Peaks of the listed yaw indices (of yaw_steps over the circle); *stopped when keep_going
  // said so before every yaw was done.
  std::vector<Peak> Correlate(const std::vector<int>& yaws, int yaw_steps,
                              const SearchWindow* window, int threads,
                              const std::function<bool()>& keep_going, bool* stopped) const;

 private:
  SearchFrame frame_;
  ModelRenderer render_;
  PeakParams peaks_;
  Raster scene_a_, scene_b_;
  std::vector<std::complex<float>> spec_a_, spec_b_;
};

}  // namespace atlas::alignment
