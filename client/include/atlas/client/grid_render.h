// atlasctl render's picture of a region: the grid's cells seen from above, occupied cells
// coloured by the height of their column's top voxel (the ramp of top_down_image.h) or, by
// robot, in the colour of the robot whose submap holds that voxel (darker = lower); free space
// light grey, unknown white; each merged submap's outline (its bounding box's footprint under its
// pose) with its id; and a legend (height ramp, cell kinds, robots, a scale bar in metres).
// Every cell is a block of whole pixels, so a picture is about min_long_side_pixels wide or more.
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "atlas/client/drawing.h"
#include "atlas/client/grid_map.h"
#include "atlas/client/png_writer.h"

namespace atlas::client {

struct RenderParams {
  int min_long_side_pixels = 1200;  // cells grow by whole pixels until the map's long side is
                                    // at least this, pixels
  bool by_robot = false;            // tint occupied cells by robot (needs the grid's sources)
  int text_scale = 2;               // pixels per font pixel
};

// Where the map lies in the picture.
struct RenderLayout {
  int cell_pixels = 1;  // pixels per cell side
  int map_x = 0;        // pixels: the map area's top-left corner
  int map_y = 0;
  int map_width = 0;  // pixels
  int map_height = 0;
  float min_z = 0.0f;  // metres: the height ramp's low end (lowest top voxel)
  float max_z = 0.0f;  // metres: its high end
};

struct RenderedPicture {
  RgbImage image;
  RenderLayout layout;
  std::vector<std::string> robots;  // robot ids in palette order (RobotColor(i))
};

// The colour of the i-th robot, and a colour shaded for height t in [0, 1] (dark low, full high).
Rgb RobotColor(size_t index);
Rgb ShadedColor(const Rgb& color, double t);

// The picture pixel (column, row) of a point (x, y) of the grid's frame, metres.
void PixelOf(const RenderLayout& layout, const GridMap& map, double x, double y, int* column,
             int* row);

// The map must carry heights, and sources when params.by_robot.
RenderedPicture RenderGridPicture(const GridMap& map, const RenderParams& params = {});

}  // namespace atlas::client
