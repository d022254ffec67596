// QueryGrid2D through a real in-process server on real maps: the grid agrees with the stored
// octree searched voxel by voxel, bad requests are refused naming what is wrong, the cell cap
// holds before any work, sources name the submaps, and a deadline stops the work.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "atlas/alignment/octree_codec.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";

struct FetchedGrid {
  grpc::Status status;
  v1::GridInfo info;
  std::string cells;
  std::vector<float> top_z;
  std::vector<int32_t> sources;
};

FetchedGrid FetchGrid(v1::AtlasService::Stub& stub, const v1::QueryGrid2DRequest& request,
                      std::chrono::milliseconds deadline = std::chrono::minutes(5)) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + deadline);
  auto reader = stub.QueryGrid2D(&context, request);
  v1::QueryGrid2DResponse message;
  FetchedGrid fetched;
  while (reader->Read(&message)) {
    if (message.has_info()) {
      fetched.info = message.info();
      continue;
    }
    EXPECT_EQ(message.rows().first_row() * fetched.info.width(), fetched.cells.size());
    fetched.cells += message.rows().cells();
    fetched.top_z.insert(fetched.top_z.end(), message.rows().top_z().begin(),
                         message.rows().top_z().end());
    fetched.sources.insert(fetched.sources.end(), message.rows().sources().begin(),
                           message.rows().sources().end());
  }
  fetched.status = reader->Finish();
  return fetched;
}

v1::QueryGrid2DRequest GridRequest(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  v1::QueryGrid2DRequest request;
  request.mutable_box()->mutable_min()->set_x(min.x());
  request.mutable_box()->mutable_min()->set_y(min.y());
  request.mutable_box()->mutable_min()->set_z(min.z());
  request.mutable_box()->mutable_max()->set_x(max.x());
  request.mutable_box()->mutable_max()->set_y(max.y());
  request.mutable_box()->mutable_max()->set_z(max.z());
  return request;
}

// A room-sized box of building 079, from the floor to above head height.
v1::QueryGrid2DRequest RoomRequest() {
  // Cell centres stay clear of the faces, so the cell count does not hang on rounding.
  return GridRequest(Eigen::Vector3d(-4.01, -2.97, 0.1), Eigen::Vector3d(4.01, 3.01, 1.78));
}

Eigen::Matrix4d Moved(double yaw_deg, double x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(x, 0, 0));
  T.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  return T.matrix();
}

class GridTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    geb079_ = ReadFileBytes(kGeb079);
    ASSERT_GT(geb079_.size(), 100000u);
  }
  void UploadOk(const v1::UploadHeader& header) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, geb079_, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(WaitForJob(*stub_, response.job_id()).state(), v1::JOB_STATE_DONE);
  }
  std::string geb079_;
};

// The cell class of the column at (x, y) in [z0, z1], from the tree searched voxel by voxel.
char ColumnOf(const octomap::OcTree& tree, double x, double y, double z0, double z1) {
  const double res = tree.getResolution();
  char cell = 0;
  for (int k = static_cast<int>(std::ceil(z0 / res - 0.5)); k <= std::floor(z1 / res - 0.5); ++k) {
    const octomap::OcTreeNode* node = tree.search(x, y, (k + 0.5) * res);
    if (node == nullptr) continue;
    if (tree.isNodeOccupied(node)) return 2;
    cell = 1;
  }
  return cell;
}

TEST_F(GridTest, GridOfOneSubmapMatchesTheStoredOctreeSearchedDirectly) {
  StartServer();
  UploadOk(Header("r1", "geb079"));
  v1::QueryGrid2DRequest request = RoomRequest();
  request.set_with_heights(true);
  const FetchedGrid grid = FetchGrid(*stub_, request);
  ASSERT_TRUE(grid.status.ok()) << grid.status.error_message();
  const v1::GridInfo& info = grid.info;
  EXPECT_EQ(info.reference_submap_id(), "geb079");
  ASSERT_EQ(info.submaps_size(), 1);
  EXPECT_EQ(info.submaps(0).robot_id(), "r1");
  EXPECT_NEAR(info.resolution(), 0.08, 1e-9);  // the stored resolution
  // 8 x 6 m at 8 cm: the columns whose centre lies in the box.
  EXPECT_EQ(info.width(), 100u);
  EXPECT_EQ(info.height(), 75u);
  ASSERT_EQ(grid.cells.size(), 100u * 75u);
  ASSERT_EQ(grid.top_z.size(), grid.cells.size());
  EXPECT_EQ(info.occupied_cells() + info.free_cells() + info.unknown_cells(), grid.cells.size());

  auto tree = alignment::DecodeOctree(geb079_, alignment::OctreeFormat::kBinary);
  ASSERT_TRUE(tree.ok()) << tree.status();
  size_t mismatches = 0, occupied = 0, free = 0;
  for (uint32_t j = 0; j < info.height(); ++j) {
    for (uint32_t i = 0; i < info.width(); ++i) {
      const size_t cell = j * info.width() + i;
      const char expected = ColumnOf(**tree, info.origin_x() + (i + 0.5) * info.resolution(),
                                     info.origin_y() + (j + 0.5) * info.resolution(), 0.1, 1.78);
      mismatches += grid.cells[cell] != expected;
      occupied += expected == 2;
      free += expected == 1;
      if (grid.cells[cell] == 2) {
        EXPECT_GE(grid.top_z[cell], 0.1);
        EXPECT_LE(grid.top_z[cell], 1.78);
      } else {
        EXPECT_TRUE(std::isnan(grid.top_z[cell]));
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(info.occupied_cells(), occupied);
  EXPECT_EQ(info.free_cells(), free);
  EXPECT_GT(occupied, grid.cells.size() / 50);  // walls
  EXPECT_GT(free, grid.cells.size() / 10);      // the room's floor space
}

TEST_F(GridTest, BandAndResolutionShapeTheGrid) {
  StartServer();
  UploadOk(Header("r1", "geb079"));
  const FetchedGrid full = FetchGrid(*stub_, RoomRequest());
  ASSERT_TRUE(full.status.ok()) << full.status.error_message();
  v1::QueryGrid2DRequest request = RoomRequest();
  request.mutable_band()->set_min_z(1.0);
  request.mutable_band()->set_max_z(1.2);
  const FetchedGrid slice = FetchGrid(*stub_, request);
  ASSERT_TRUE(slice.status.ok()) << slice.status.error_message();
  EXPECT_DOUBLE_EQ(slice.info.band_min_z(), 1.0);
  EXPECT_EQ(slice.info.width(), full.info.width());
  EXPECT_LT(slice.info.occupied_cells(), full.info.occupied_cells());
  for (size_t i = 0; i < slice.cells.size(); ++i) {
    if (slice.cells[i] == 2) {
      EXPECT_EQ(full.cells[i], 2) << "cell " << i;
    }
  }
  request = RoomRequest();
  request.set_resolution(0.16);
  const FetchedGrid coarse = FetchGrid(*stub_, request);
  ASSERT_TRUE(coarse.status.ok()) << coarse.status.error_message();
  EXPECT_EQ(coarse.info.width(), 50u);
  EXPECT_EQ(coarse.info.height(), 38u);
  EXPECT_GT(coarse.info.occupied_cells(), 0u);
}

TEST_F(GridTest, BadRequestsAreRefusedNamingTheProblem) {
  StartServer();
  UploadOk(Header("r1", "geb079"));
  struct Case {
    std::string name;
    v1::QueryGrid2DRequest request;
    grpc::StatusCode code;
    std::string message;
  };
  std::vector<Case> cases;
  cases.push_back({"no box", v1::QueryGrid2DRequest(), grpc::StatusCode::INVALID_ARGUMENT, "box"});
  cases.push_back({"inverted box", GridRequest(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1)),
                   grpc::StatusCode::INVALID_ARGUMENT, "box"});
  cases.push_back({"NaN box", GridRequest(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(1, 1, 1)),
                   grpc::StatusCode::INVALID_ARGUMENT, "box"});
  Case band{"band outside the box", RoomRequest(), grpc::StatusCode::INVALID_ARGUMENT,
            "outside the box's z range"};
  band.request.mutable_band()->set_min_z(0.0);
  band.request.mutable_band()->set_max_z(1.0);
  cases.push_back(band);
  Case inverted{"inverted band", RoomRequest(), grpc::StatusCode::INVALID_ARGUMENT, "min <= max"};
  inverted.request.mutable_band()->set_min_z(1.5);
  inverted.request.mutable_band()->set_max_z(1.0);
  cases.push_back(inverted);
  Case nan_band{"NaN band", RoomRequest(), grpc::StatusCode::INVALID_ARGUMENT, "finite"};
  nan_band.request.mutable_band()->set_min_z(NAN);
  nan_band.request.mutable_band()->set_max_z(1.0);
  cases.push_back(nan_band);
  Case fine{"too fine", RoomRequest(), grpc::StatusCode::INVALID_ARGUMENT, "finer than the finest"};
  fine.request.set_resolution(0.01);
  cases.push_back(fine);
  Case thin{"no cell", GridRequest(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0.02, 1, 1)),
            grpc::StatusCode::INVALID_ARGUMENT, "holds no"};
  cases.push_back(thin);
  Case unknown{"unknown reference", RoomRequest(), grpc::StatusCode::NOT_FOUND, "not found"};
  unknown.request.set_reference_submap_id("nobody");
  cases.push_back(unknown);
  for (const Case& c : cases) {
    const FetchedGrid grid = FetchGrid(*stub_, c.request);
    EXPECT_EQ(grid.status.error_code(), c.code) << c.name << ": " << grid.status.error_message();
    EXPECT_NE(grid.status.error_message().find(c.message), std::string::npos)
        << c.name << ": " << grid.status.error_message();
  }
  EXPECT_EQ(List().size(), 1u);  // nothing stored was lost
}

TEST_F(GridTest, TooManyCellsOrBytesAreRefusedBeforeWork) {
  config_.region_max_grid_cells = 5000;
  StartServer();
  UploadOk(Header("r1", "geb079"));
  const FetchedGrid grid = FetchGrid(*stub_, RoomRequest());  // 7500 cells
  EXPECT_EQ(grid.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(grid.status.error_message().find("region_max_grid_cells (5000)"), std::string::npos)
      << grid.status.error_message();
  EXPECT_EQ(server_->coordinator().regions().stopped_queries(), 0u);
  v1::QueryGrid2DRequest coarse = RoomRequest();
  coarse.set_resolution(0.16);
  EXPECT_TRUE(FetchGrid(*stub_, coarse).status.ok());
}

TEST_F(GridTest, SourcesNameTheSubmapWhoseVoxelIsHighest) {
  StartServer();
  UploadOk(Header("r1", "geb079"));
  UploadOk(RelativeHeader("r2", "moved", "geb079", Moved(90, 2.0)));
  v1::QueryGrid2DRequest request = RoomRequest();
  request.set_with_heights(true);
  request.set_with_sources(true);
  const FetchedGrid grid = FetchGrid(*stub_, request);
  ASSERT_TRUE(grid.status.ok()) << grid.status.error_message();
  ASSERT_EQ(grid.info.submaps_size(), 2);
  ASSERT_EQ(grid.sources.size(), grid.cells.size());
  std::set<int32_t> seen;
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    if (grid.cells[i] == 2) {
      ASSERT_GE(grid.sources[i], 0) << "occupied cell " << i << " has no source";
      seen.insert(grid.sources[i]);
    } else if (grid.cells[i] == 0) {
      EXPECT_EQ(grid.sources[i], -1) << "unknown cell " << i;
    }
  }
  EXPECT_EQ(seen.size(), 2u);  // both submaps hold top voxels in the room
  const v1::Matrix4& moved = grid.info.submaps(1).t_region_submap();
  ASSERT_EQ(moved.m_size(), 16);
  EXPECT_NEAR(std::abs(moved.m(1)), 1.0, 0.1);  // turned by about 90 degrees
}

TEST_F(GridTest, DeadlineStopsALongGridQuery) {
  config_.region_max_voxels = 2'000'000'000;
  StartServer();
  UploadOk(Header("r1", "base"));
  for (int i = 1; i <= 6; ++i) {
    UploadOk(RelativeHeader("r1", "copy" + std::to_string(i), "base", Moved(4.0 * i, 0)));
  }
  v1::QueryGrid2DRequest request =
      GridRequest(Eigen::Vector3d(-100, -100, -100), Eigen::Vector3d(100, 100, 100));
  request.set_with_sources(true);
  const FetchedGrid grid = FetchGrid(*stub_, request, std::chrono::milliseconds(200));
  EXPECT_EQ(grid.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  RegionService& regions = server_->coordinator().regions();
  for (int i = 0; i < 3000 && regions.stopped_queries() < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(regions.stopped_queries(), 1u);
  EXPECT_TRUE(FetchGrid(*stub_, RoomRequest()).status.ok());  // and serves the next
}

}  // namespace
}  // namespace atlas::server::testing
