#include "atlas/client/map_server_files.h"

#include "absl/strings/str_format.h"

namespace atlas::client {

uint8_t PgmValue(GridCellValue cell) {
  switch (cell) {
    case GridCellValue::kOccupied:
      return kPgmOccupied;
    case GridCellValue::kFree:
      return kPgmFree;
    case GridCellValue::kUnknown:
      break;
  }
  return kPgmUnknown;
}

std::string EncodePgm(const GridMap& map) {
  std::string out = absl::StrFormat("P5\n# octoatlas %.3f m/pix\n%d %d\n255\n",
                                    map.info.resolution(), map.width(), map.height());
  out.reserve(out.size() + map.cells.size());
  for (int row = 0; row < map.height(); ++row) {
    const int y = map.height() - 1 - row;  // the image's top row is the maximum y
    for (int x = 0; x < map.width(); ++x)
      out.push_back(static_cast<char>(PgmValue(map.Cell(x, y))));
  }
  return out;
}

std::string MapServerYaml(const GridMap& map, const std::string& image_file) {
  return absl::StrFormat(
      "image: %s\nresolution: %.6f\norigin: [%.6f, %.6f, 0.000000]\nnegate: 0\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\n",
      image_file, map.info.resolution(), map.info.origin_x(), map.info.origin_y());
}

RgbImage GridImage(const GridMap& map) {
  RgbImage image(map.width(), map.height());
  for (int row = 0; row < map.height(); ++row) {
    const int y = map.height() - 1 - row;
    for (int x = 0; x < map.width(); ++x) {
      const uint8_t v = PgmValue(map.Cell(x, y));
      image.Set(x, row, v, v, v);
    }
  }
  return image;
}

}  // namespace atlas::client
