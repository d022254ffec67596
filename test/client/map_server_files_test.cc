#include "atlas/client/map_server_files.h"

#include <gtest/gtest.h>

#include <cmath>

#include "atlas/client/grid_map.h"

namespace atlas::client {
namespace {

// A 3 x 2 grid: row 0 (minimum y) = occupied, free, unknown; row 1 = free, free, occupied.
GridMap SmallGrid() {
  GridMap map;
  map.info.set_width(3);
  map.info.set_height(2);
  map.info.set_resolution(0.05);
  map.info.set_origin_x(-1.5);
  map.info.set_origin_y(2.25);
  v1::GridRows rows;
  rows.set_first_row(0);
  rows.set_cells(std::string("\x02\x01\x00\x01\x01\x02", 6));
  EXPECT_TRUE(AppendGridRows(rows, map).ok());
  return map;
}

TEST(MapServerFiles, PgmHasMapSaverValuesWithTheTopRowAtMaximumY) {
  const std::string pgm = EncodePgm(SmallGrid());
  const std::string header = "P5\n# octoatlas 0.050 m/pix\n3 2\n255\n";
  ASSERT_EQ(pgm.substr(0, header.size()), header);
  const std::string pixels = pgm.substr(header.size());
  ASSERT_EQ(pixels.size(), 6u);
  // Image row 0 is grid row 1.
  EXPECT_EQ(static_cast<uint8_t>(pixels[0]), kPgmFree);
  EXPECT_EQ(static_cast<uint8_t>(pixels[2]), kPgmOccupied);
  EXPECT_EQ(static_cast<uint8_t>(pixels[3]), kPgmOccupied);
  EXPECT_EQ(static_cast<uint8_t>(pixels[4]), kPgmFree);
  EXPECT_EQ(static_cast<uint8_t>(pixels[5]), kPgmUnknown);
  EXPECT_EQ(kPgmUnknown, 205);
  EXPECT_EQ(kPgmFree, 254);
}

TEST(MapServerFiles, YamlNamesTheImageResolutionOriginAndThresholds) {
  EXPECT_EQ(MapServerYaml(SmallGrid(), "map.pgm"),
            "image: map.pgm\nresolution: 0.050000\norigin: [-1.500000, 2.250000, 0.000000]\n"
            "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

TEST(MapServerFiles, GridImageHasThePgmGreys) {
  const RgbImage image = GridImage(SmallGrid());
  ASSERT_EQ(image.width, 3);
  ASSERT_EQ(image.height, 2);
  EXPECT_EQ(image.At(0, 1)[0], kPgmOccupied);
  EXPECT_EQ(image.At(2, 1)[1], kPgmUnknown);
  EXPECT_EQ(image.At(1, 0)[2], kPgmFree);
}

TEST(GridMapRows, RefusesRowsOutOfOrderOfTheWrongLengthOrWithBadValues) {
  GridMap map;
  map.info.set_width(2);
  map.info.set_height(2);
  v1::GridRows rows;
  rows.set_first_row(1);
  rows.set_cells(std::string(2, '\0'));
  EXPECT_EQ(AppendGridRows(rows, map).code(), absl::StatusCode::kDataLoss);  // row 0 first
  rows.set_first_row(0);
  rows.set_cells(std::string(3, '\0'));
  EXPECT_EQ(AppendGridRows(rows, map).code(), absl::StatusCode::kDataLoss);  // not whole rows
  rows.set_cells(std::string("\x00\x07", 2));
  EXPECT_EQ(AppendGridRows(rows, map).code(), absl::StatusCode::kDataLoss);  // no such value
  map.cells.clear();
  rows.set_cells(std::string(2, '\x01'));
  rows.add_sources(0);
  rows.add_sources(0);
  EXPECT_EQ(AppendGridRows(rows, map).code(), absl::StatusCode::kDataLoss);  // no submap 0
  map = GridMap();
  map.info.set_width(2);
  map.info.set_height(2);
  rows.clear_sources();
  ASSERT_TRUE(AppendGridRows(rows, map).ok());
  EXPECT_EQ(CheckGridComplete(map, false, false).code(), absl::StatusCode::kDataLoss);
  rows.set_first_row(1);
  ASSERT_TRUE(AppendGridRows(rows, map).ok());
  EXPECT_TRUE(CheckGridComplete(map, false, false).ok());
  EXPECT_EQ(CheckGridComplete(map, true, false).code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace atlas::client
