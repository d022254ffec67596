// A 2D occupancy grid in the ROS map_server format, as map_saver writes it: a binary PGM (P5)
// with occupied = 0, free = 254, unknown = 205, the top row at the maximum y; and a YAML file
// naming the image, the resolution, the origin (the pose of the lower-left pixel, x y yaw) and
// the thresholds that read those values back (negate 0, occupied_thresh 0.65,
// free_thresh 0.196). The PNG picture of the grid has the same pixels in grey.
//
// Thread safety: free functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include "atlas/client/grid_map.h"
#include "atlas/client/png_writer.h"

namespace atlas::client {

constexpr uint8_t kPgmOccupied = 0;
constexpr uint8_t kPgmFree = 254;
constexpr uint8_t kPgmUnknown = 205;

// The grey value of a cell in the map_server image.
uint8_t PgmValue(GridCellValue cell);

// The PGM file's bytes. The grid must have at least one cell.
std::string EncodePgm(const GridMap& map);

// The YAML file's text; `image_file` is written as given (map_server reads it relative to the
// YAML file's folder).
std::string MapServerYaml(const GridMap& map, const std::string& image_file);

// The same picture as the PGM, as RGB.
RgbImage GridImage(const GridMap& map);

}  // namespace atlas::client
