// atlasctl render's picture on real maps: two robots' copies of building 079 in one component,
// served by a real in-process atlasd, fetched with AtlasClient::QueryGrid2D and rendered. The
// picture has the layout's size, outline pixels on each submap's footprint and occupied cells in
// the colour of the robot whose submap holds their top voxel.
#include "atlas/client/grid_render.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "atlas/client/atlas_client.h"
#include "server_fixture.h"

namespace atlas::client {
namespace {

using server::testing::Header;
using server::testing::RelativeHeader;

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

class RenderTest : public server::testing::ServerTest {
 protected:
  void UploadOk(const v1::UploadHeader& header, const std::string& bytes) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = server::testing::Upload(*stub_, header, bytes, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(server::testing::WaitForJob(*stub_, response.job_id()).state(), v1::JOB_STATE_DONE);
  }
  // The grid of the base's bounding box, grown by `margin` metres on x and y, from 0.1 to 2 m.
  absl::StatusOr<GridMap> Fetch(bool with_sources, double margin) {
    AtlasClient client(channel_, AtlasClientParams{});
    const std::vector<v1::SubmapInfo> submaps = List();
    const v1::Box& bounds = submaps.at(0).bounding_box();
    v1::QueryGrid2DRequest request;
    auto* box = request.mutable_box();
    box->mutable_min()->set_x(bounds.min().x() - margin);
    box->mutable_min()->set_y(bounds.min().y() - margin);
    box->mutable_min()->set_z(0.1);
    box->mutable_max()->set_x(bounds.max().x() + margin);
    box->mutable_max()->set_y(bounds.max().y() + margin);
    box->mutable_max()->set_z(2.0);
    request.set_with_heights(true);
    request.set_with_sources(with_sources);
    return client.QueryGrid2D(request);
  }
};

bool Same(const uint8_t* pixel, const Rgb& color) {
  return pixel[0] == color[0] && pixel[1] == color[1] && pixel[2] == color[2];
}

TEST_F(RenderTest, OutlinesAndRobotTintsOnRealMaps) {
  StartServer();
  const std::string geb079 = server::testing::ReadFileBytes(kGeb079);
  UploadOk(Header("r1", "base"), geb079);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(2.0, 0, 0));
  T.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  UploadOk(RelativeHeader("r2", "turned", "base", T.matrix()), geb079);
  absl::StatusOr<GridMap> map = Fetch(/*with_sources=*/true, /*margin=*/1.0);
  ASSERT_TRUE(map.ok()) << map.status();
  ASSERT_EQ(map->info.submaps_size(), 2);
  ASSERT_EQ(map->info.submaps(0).submap_id(), "base");

  RenderParams params;
  params.by_robot = true;
  const RenderedPicture picture = RenderGridPicture(*map, params);
  const RenderLayout& layout = picture.layout;
  // Cells drawn as the smallest whole-pixel blocks that make the long side 1200 pixels or more.
  const int long_side = std::max(map->width(), map->height());
  EXPECT_GE(long_side * layout.cell_pixels, 1200);
  EXPECT_LT(long_side * (layout.cell_pixels - 1), 1200);
  EXPECT_EQ(layout.map_width, map->width() * layout.cell_pixels);
  EXPECT_EQ(layout.map_height, map->height() * layout.cell_pixels);
  EXPECT_EQ(picture.image.width, layout.map_x + layout.map_width + 32 + 320);
  EXPECT_GE(picture.image.height, layout.map_y + layout.map_height);
  ASSERT_EQ(picture.robots, (std::vector<std::string>{"r1", "r2"}));

  // Each occupied cell's block centre has its robot's colour, shaded by its height.
  size_t tinted[2] = {0, 0}, occupied = 0;
  const double span = layout.max_z - layout.min_z;
  for (int y = 0; y < map->height(); ++y) {
    for (int x = 0; x < map->width(); ++x) {
      const size_t i = map->Index(x, y);
      if (map->cells[i] != static_cast<uint8_t>(GridCellValue::kOccupied)) continue;
      ++occupied;
      const int robot = map->info.submaps(map->sources[i]).robot_id() == "r1" ? 0 : 1;
      const Rgb expected = ShadedColor(RobotColor(robot), (map->top_z[i] - layout.min_z) / span);
      int column = 0, row = 0;
      PixelOf(layout, *map, map->info.origin_x() + (x + 0.5) * map->info.resolution(),
              map->info.origin_y() + (y + 0.5) * map->info.resolution(), &column, &row);
      tinted[robot] += Same(picture.image.At(column, row), expected);
    }
  }
  ASSERT_GT(occupied, 500u);
  EXPECT_GT(tinted[0], occupied / 10);
  EXPECT_GT(tinted[1], occupied / 10);
  EXPECT_GT(tinted[0] + tinted[1], occupied * 8 / 10);  // outlines and ids cover the rest

  // Outline pixels along every footprint edge that lies inside the map area.
  for (int s = 0; s < 2; ++s) {
    const v1::GridSubmap& submap = map->info.submaps(s);
    const Rgb outline = ShadedColor(RobotColor(submap.robot_id() == "r1" ? 0 : 1), 0.0);
    const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(
        submap.t_region_submap().m().data());
    const v1::Box& b = submap.bounding_box();
    const Eigen::Vector4d corners[4] = {{b.min().x(), b.min().y(), b.min().z(), 1},
                                        {b.max().x(), b.min().y(), b.min().z(), 1},
                                        {b.max().x(), b.max().y(), b.min().z(), 1},
                                        {b.min().x(), b.max().y(), b.min().z(), 1}};
    size_t on_outline = 0, inside = 0;
    for (int c = 0; c < 4; ++c) {
      for (double f = 0.1; f < 0.95; f += 0.1) {
        const Eigen::Vector4d p = M * (corners[c] + f * (corners[(c + 1) % 4] - corners[c]));
        int column = 0, row = 0;
        PixelOf(layout, *map, p.x(), p.y(), &column, &row);
        if (column < layout.map_x || row < layout.map_y ||
            column >= layout.map_x + layout.map_width || row >= layout.map_y + layout.map_height) {
          continue;
        }
        ++inside;
        on_outline += Same(picture.image.At(column, row), outline);
      }
    }
    EXPECT_GT(inside, 0u) << submap.submap_id();
    if (s == 0) {
      EXPECT_EQ(inside, 36u);  // the base's bounds lie 1 m inside the grid
    }
    EXPECT_GE(on_outline * 10, inside * 8)
        << submap.submap_id() << ": " << on_outline << " of " << inside;
  }
}

TEST_F(RenderTest, HeightColouredWithoutSources) {
  StartServer();
  UploadOk(Header("r1", "base"), server::testing::ReadFileBytes(kGeb079));
  absl::StatusOr<GridMap> map = Fetch(/*with_sources=*/false, /*margin=*/-2.0);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_TRUE(map->sources.empty());
  const RenderedPicture picture = RenderGridPicture(*map);
  std::set<std::array<uint8_t, 3>> colours;
  for (int y = 0; y < map->height(); ++y) {
    for (int x = 0; x < map->width(); ++x) {
      if (map->Cell(x, y) != GridCellValue::kOccupied) continue;
      int column = 0, row = 0;
      PixelOf(picture.layout, *map, map->info.origin_x() + (x + 0.5) * map->info.resolution(),
              map->info.origin_y() + (y + 0.5) * map->info.resolution(), &column, &row);
      const uint8_t* p = picture.image.At(column, row);
      colours.insert({p[0], p[1], p[2]});
    }
  }
  EXPECT_GT(colours.size(), 10u);  // a ramp of heights, not one colour
  EXPECT_LT(picture.layout.min_z, picture.layout.max_z);
}

}  // namespace
}  // namespace atlas::client
