#include "atlas/client/grid_render.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_format.h"
#include "atlas/client/top_down_image.h"

namespace atlas::client {
namespace {

constexpr int kMargin = 16;         // pixels around the map and the legend
constexpr int kLegendWidth = 320;   // pixels
constexpr int kRampWidth = 220;     // pixels
constexpr int kSwatch = 16;         // pixels
const Rgb kFree = {211, 211, 211};  // light grey, as region --png draws free space
const Rgb kUnknown = {255, 255, 255};
const Rgb kInk = {20, 20, 20};
const Rgb kOutline = {40, 40, 40};

RenderLayout ChooseLayout(const GridMap& map, const RenderParams& params) {
  RenderLayout layout;
  const int long_side = std::max(map.width(), map.height());
  layout.cell_pixels = std::max(1, (params.min_long_side_pixels + long_side - 1) / long_side);
  layout.map_x = kMargin;
  layout.map_y = kMargin;
  layout.map_width = map.width() * layout.cell_pixels;
  layout.map_height = map.height() * layout.cell_pixels;
  float low = INFINITY, high = -INFINITY;
  for (float z : map.top_z) {
    if (std::isfinite(z)) {
      low = std::min(low, z);
      high = std::max(high, z);
    }
  }
  layout.min_z = std::isfinite(low) ? low : 0.0f;
  layout.max_z = std::isfinite(high) ? high : 0.0f;
  return layout;
}

// Robot ids in sorted order, so that a robot keeps its colour across pictures of one atlas.
std::vector<std::string> RobotsOf(const GridMap& map) {
  std::vector<std::string> robots;
  for (const v1::GridSubmap& submap : map.info.submaps()) robots.push_back(submap.robot_id());
  std::sort(robots.begin(), robots.end());
  robots.erase(std::unique(robots.begin(), robots.end()), robots.end());
  return robots;
}

size_t RobotIndex(const std::vector<std::string>& robots, const std::string& robot_id) {
  return std::lower_bound(robots.begin(), robots.end(), robot_id) - robots.begin();
}

Rgb HeightRgb(double t) {
  uint8_t rgb[3];
  HeightColor(t, rgb);
  return {rgb[0], rgb[1], rgb[2]};
}

Rgb CellColor(const GridMap& map, size_t i, const RenderedPicture& picture, bool by_robot) {
  if (map.cells[i] == static_cast<uint8_t>(GridCellValue::kFree)) return kFree;
  if (map.cells[i] != static_cast<uint8_t>(GridCellValue::kOccupied)) return kUnknown;
  const RenderLayout& layout = picture.layout;
  const double span = layout.max_z - layout.min_z;
  const double t = span > 0 ? (map.top_z[i] - layout.min_z) / span : 0.5;
  if (!by_robot || map.sources[i] < 0) return HeightRgb(t);
  const std::string& robot = map.info.submaps(map.sources[i]).robot_id();
  return ShadedColor(RobotColor(RobotIndex(picture.robots, robot)), t);
}

void DrawCells(const GridMap& map, bool by_robot, RenderedPicture& picture) {
  const RenderLayout& layout = picture.layout;
  for (int y = 0; y < map.height(); ++y) {
    const int row = layout.map_y + (map.height() - 1 - y) * layout.cell_pixels;  // +y up
    for (int x = 0; x < map.width(); ++x) {
      const Rgb color = CellColor(map, map.Index(x, y), picture, by_robot);
      FillRect(picture.image, layout.map_x + x * layout.cell_pixels, row, layout.cell_pixels,
               layout.cell_pixels, color);
    }
  }
}

Rgb OutlineColor(const GridMap& map, int submap, const RenderedPicture& picture, bool by_robot) {
  if (!by_robot) return kOutline;
  const Rgb robot = RobotColor(RobotIndex(picture.robots, map.info.submaps(submap).robot_id()));
  return ShadedColor(robot, 0.0);
}

// The submap's bounding box footprint moved by its pose, as picture pixels.
std::array<std::array<int, 2>, 4> FootprintPixels(const GridMap& map, const RenderLayout& layout,
                                                  const v1::GridSubmap& submap) {
  const v1::Box& box = submap.bounding_box();
  const auto& m = submap.t_region_submap().m();  // 16 numbers: the server sends rigid poses
  const double corners[4][2] = {{box.min().x(), box.min().y()},
                                {box.max().x(), box.min().y()},
                                {box.max().x(), box.max().y()},
                                {box.min().x(), box.max().y()}};
  std::array<std::array<int, 2>, 4> pixels{};
  for (int c = 0; c < 4; ++c) {
    const double x = corners[c][0], y = corners[c][1], z = box.min().z();
    const double rx = m[0] * x + m[1] * y + m[2] * z + m[3];
    const double ry = m[4] * x + m[5] * y + m[6] * z + m[7];
    PixelOf(layout, map, rx, ry, &pixels[c][0], &pixels[c][1]);
  }
  return pixels;
}

void DrawLabel(RgbImage& image, int x, int y, const std::string& text, int scale) {
  const int pad = scale;
  FillRect(image, x - pad, y - pad, TextWidth(text, scale) + 2 * pad, TextHeight(scale) + 2 * pad,
           kUnknown);
  DrawText(image, x, y, text, scale, kInk);
}

void DrawOutlines(const GridMap& map, const RenderParams& params, RenderedPicture& picture) {
  for (int s = 0; s < map.info.submaps_size(); ++s) {
    const auto corners = FootprintPixels(map, picture.layout, map.info.submaps(s));
    const Rgb color = OutlineColor(map, s, picture, params.by_robot);
    for (int c = 0; c < 4; ++c) {
      const auto& a = corners[c];
      const auto& b = corners[(c + 1) % 4];
      DrawLine(picture.image, a[0], a[1], b[0], b[1], 2, color);
    }
  }
  // Ids after every outline, so that no line crosses a label; each at its footprint's top corner.
  for (int s = 0; s < map.info.submaps_size(); ++s) {
    const auto corners = FootprintPixels(map, picture.layout, map.info.submaps(s));
    const auto top = *std::min_element(corners.begin(), corners.end(),
                                       [](const auto& a, const auto& b) { return a[1] < b[1]; });
    const RenderLayout& l = picture.layout;
    const std::string& id = map.info.submaps(s).submap_id();
    const int x =
        std::clamp(top[0] + 6, l.map_x, l.map_x + l.map_width - TextWidth(id, params.text_scale));
    const int y =
        std::clamp(top[1] + 6, l.map_y, l.map_y + l.map_height - TextHeight(params.text_scale));
    DrawLabel(picture.image, x, y, id, params.text_scale);
  }
}

// The legend's rows, top to bottom, from (x, y); returns the y below the last.
int DrawHeightRamp(RgbImage& image, int x, int y, const RenderedPicture& picture, bool by_robot,
                   int scale) {
  DrawText(image, x, y, by_robot ? "height (m), dark = low" : "height of the top (m)", scale, kInk);
  y += TextHeight(scale) + 2 * scale;
  for (int i = 0; i < kRampWidth; ++i) {
    const double t = static_cast<double>(i) / (kRampWidth - 1);
    FillRect(image, x + i, y, 1, kSwatch, by_robot ? ShadedColor(kFree, t) : HeightRgb(t));
  }
  y += kSwatch + scale;
  const std::string low = absl::StrFormat("%.2f", picture.layout.min_z);
  const std::string high = absl::StrFormat("%.2f", picture.layout.max_z);
  DrawText(image, x, y, low, scale, kInk);
  DrawText(image, x + kRampWidth - TextWidth(high, scale), y, high, scale, kInk);
  return y + TextHeight(scale) + 6 * scale;
}

int DrawSwatchRow(RgbImage& image, int x, int y, const Rgb& color, const std::string& label,
                  int scale) {
  FillRect(image, x, y, kSwatch, kSwatch, kInk);
  FillRect(image, x + 1, y + 1, kSwatch - 2, kSwatch - 2, color);
  DrawText(image, x + kSwatch + 4 * scale, y + (kSwatch - TextHeight(scale)) / 2, label, scale,
           kInk);
  return y + kSwatch + 3 * scale;
}

// A bar of a round length (1, 2 or 5 times a power of ten metres) at most kRampWidth pixels.
int DrawScaleBar(RgbImage& image, int x, int y, const GridMap& map, const RenderLayout& layout,
                 int scale) {
  const double metres_per_pixel = map.info.resolution() / layout.cell_pixels;
  const double longest = kRampWidth * metres_per_pixel;
  double length = std::pow(10.0, std::floor(std::log10(longest)));
  for (double step : {5.0, 2.0}) {
    if (length * step <= longest) {
      length *= step;
      break;
    }
  }
  const int pixels = static_cast<int>(std::lround(length / metres_per_pixel));
  FillRect(image, x, y, pixels, 6, kInk);
  FillRect(image, x, y - 4, 2, 14, kInk);
  FillRect(image, x + pixels - 2, y - 4, 2, 14, kInk);
  DrawText(image, x, y + 14, absl::StrFormat("%g m", length), scale, kInk);
  return y + 14 + TextHeight(scale);
}

int DrawLegend(const GridMap& map, const RenderParams& params, RenderedPicture& picture) {
  RgbImage& image = picture.image;
  const int scale = params.text_scale;
  const int x = picture.layout.map_x + picture.layout.map_width + 2 * kMargin;
  int y = kMargin;
  y = DrawHeightRamp(image, x, y, picture, params.by_robot, scale);
  y = DrawSwatchRow(image, x, y, kFree, "free", scale);
  y = DrawSwatchRow(image, x, y, kUnknown, "unknown", scale);
  if (params.by_robot) {
    for (size_t r = 0; r < picture.robots.size(); ++r) {
      y = DrawSwatchRow(image, x, y, RobotColor(r), "robot " + picture.robots[r], scale);
    }
  }
  y += 2 * scale;
  DrawLine(image, x, y + kSwatch / 2, x + kSwatch, y + kSwatch / 2, 2, kOutline);
  DrawText(image, x + kSwatch + 4 * scale, y + (kSwatch - TextHeight(scale)) / 2,
           "submap bounds, id", scale, kInk);
  y += kSwatch + 9 * scale;
  return DrawScaleBar(image, x, y, map, picture.layout, scale) + kMargin;
}

}  // namespace

Rgb RobotColor(size_t index) {
  static constexpr Rgb kPalette[] = {{230, 120, 0}, {0, 110, 220}, {0, 160, 70},   {200, 0, 160},
                                     {140, 90, 40}, {0, 170, 170}, {120, 60, 200}, {150, 150, 0}};
  return kPalette[index % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

Rgb ShadedColor(const Rgb& color, double t) {
  const double shade = 0.45 + 0.55 * std::clamp(t, 0.0, 1.0);
  return {static_cast<uint8_t>(std::lround(color[0] * shade)),
          static_cast<uint8_t>(std::lround(color[1] * shade)),
          static_cast<uint8_t>(std::lround(color[2] * shade))};
}

void PixelOf(const RenderLayout& layout, const GridMap& map, double x, double y, int* column,
             int* row) {
  const double cells_x = (x - map.info.origin_x()) / map.info.resolution();
  const double cells_y = (y - map.info.origin_y()) / map.info.resolution();
  *column = layout.map_x + static_cast<int>(std::lround(cells_x * layout.cell_pixels));
  *row =
      layout.map_y + static_cast<int>(std::lround((map.height() - cells_y) * layout.cell_pixels));
}

RenderedPicture RenderGridPicture(const GridMap& map, const RenderParams& params) {
  RenderedPicture picture;
  picture.layout = ChooseLayout(map, params);
  picture.robots = RobotsOf(map);
  const RenderLayout& layout = picture.layout;
  // The legend's height is known only once drawn: draw it on a tall canvas, then cut.
  const int width = layout.map_x + layout.map_width + 2 * kMargin + kLegendWidth;
  const int tall = std::max(layout.map_y + layout.map_height + kMargin, 2000);
  picture.image = RgbImage(width, tall);
  DrawCells(map, params.by_robot, picture);
  DrawOutlines(map, params, picture);
  const int legend_bottom = DrawLegend(map, params, picture);
  const int height = std::max(layout.map_y + layout.map_height + kMargin, legend_bottom);
  picture.image.height = height;
  picture.image.pixels.resize(static_cast<size_t>(width) * height * 3);
  return picture;
}

}  // namespace atlas::client
