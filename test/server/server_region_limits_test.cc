// Region queries through a real in-process server: bounded before any work starts, and stopped
// when the client cancels or its deadline passes, after which the server serves the next call.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <future>

#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
const std::string kCampus = std::string(ATLAS_TEST_DATA_DIR) + "/fr_campus.bt";
const std::string kFr079 = std::string(ATLAS_TEST_DATA_DIR) + "/fr_079.bt";

Eigen::Matrix4d Turn(double yaw_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  return T.matrix();
}

v1::QueryRegionRequest BoxRequest(double lo, double hi) {
  v1::QueryRegionRequest request;
  request.mutable_box()->mutable_min()->set_x(lo);
  request.mutable_box()->mutable_min()->set_y(lo);
  request.mutable_box()->mutable_min()->set_z(lo);
  request.mutable_box()->mutable_max()->set_x(hi);
  request.mutable_box()->mutable_max()->set_y(hi);
  request.mutable_box()->mutable_max()->set_z(hi);
  return request;
}

class RegionLimitsTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    geb079_ = ReadFileBytes(kGeb079);
    ASSERT_GT(geb079_.size(), 100000u);
  }
  void UploadOk(const v1::UploadHeader& header, const std::string& bytes) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, bytes, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    // Linked (its hint edge stored) before the next step queries the component.
    ASSERT_EQ(WaitForJob(*stub_, response.job_id()).state(), v1::JOB_STATE_DONE);
  }
  // geb079 as "base" and `copies` more copies turned about it by a few degrees each: a region
  // over them all resamples every copy, a query that runs for a long time.
  void UploadTurnedCopies(int copies) {
    UploadOk(Header("robot", "base"), geb079_);
    for (int i = 1; i <= copies; ++i) {
      UploadOk(RelativeHeader("robot", "copy" + std::to_string(i), "base", Turn(3.0 * i)), geb079_);
    }
  }
  bool Serves() {
    grpc::ClientContext context;
    v1::GetStatusResponse status;
    return stub_->GetStatus(&context, v1::GetStatusRequest(), &status).ok();
  }
  // Waits (bounded) until the server counts `count` stopped region queries.
  uint64_t WaitForStoppedQueries(uint64_t count) {
    RegionService& regions = server_->coordinator().regions();
    for (int i = 0; i < 3000 && regions.stopped_queries() < count; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return regions.stopped_queries();
  }
  std::string geb079_;
};

TEST_F(RegionLimitsTest, ResolutionFinerThanTheFinestStoredIsInvalid) {
  StartServer();
  UploadOk(Header("robot", "geb079"), geb079_);
  const Fetched fetched = [&] {
    v1::QueryRegionRequest request = BoxRequest(0, 1);
    request.set_resolution(0.001);
    return FetchRegion(*stub_, request, nullptr);
  }();
  EXPECT_EQ(fetched.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(fetched.status.error_message().find("finer than the finest stored resolution"),
            std::string::npos)
      << fetched.status.error_message();
  // The stored resolution itself and coarser ones are fine.
  v1::RegionInfo info;
  v1::QueryRegionRequest request = BoxRequest(0, 1);
  ASSERT_TRUE(FetchRegion(*stub_, request, &info).status.ok());
  request.set_resolution(info.resolution());
  EXPECT_TRUE(FetchRegion(*stub_, request, nullptr).status.ok());
  request.set_resolution(4 * info.resolution());
  EXPECT_TRUE(FetchRegion(*stub_, request, nullptr).status.ok());
}

TEST_F(RegionLimitsTest, HugeBoxOverMixedResolutionsIsRefusedBeforeWork) {
  StartServer();
  // 5 cm and 20 cm maps in one component: the region takes the finest resolution.
  UploadOk(Header("robot", "fr_079"), ReadFileBytes(kFr079));
  UploadOk(RelativeHeader("robot", "campus", "fr_079", Turn(10)), ReadFileBytes(kCampus));
  const Fetched fetched = FetchRegion(*stub_, BoxRequest(-1e6, 1e6), nullptr);
  EXPECT_EQ(fetched.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(fetched.status.error_message().find("region_max_voxels (40000000)"), std::string::npos)
      << fetched.status.error_message();
  EXPECT_EQ(server_->coordinator().regions().stopped_queries(), 0u);  // refused, not started
  EXPECT_TRUE(Serves());
}

TEST_F(RegionLimitsTest, ReplyByteCapRefusesTheLargerFormat) {
  // geb079's whole box at its resolution: its .ot estimate is about 20 times its .bt one.
  config_.region_max_reply_bytes = 4u << 20;
  StartServer();
  UploadOk(Header("robot", "geb079"), geb079_);
  v1::QueryRegionRequest request = BoxRequest(-100, 100);
  request.set_format(v1::OCTREE_FORMAT_BT);
  const Fetched bt = FetchRegion(*stub_, request, nullptr);
  ASSERT_TRUE(bt.status.ok()) << bt.status.error_message();
  request.set_format(v1::OCTREE_FORMAT_OT);
  const Fetched ot = FetchRegion(*stub_, request, nullptr);
  EXPECT_EQ(ot.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(ot.status.error_message().find("region_max_reply_bytes (4194304)"), std::string::npos)
      << ot.status.error_message();
}

TEST_F(RegionLimitsTest, ShortDeadlineStopsALongQueryAndTheServerAnswersTheNext) {
  config_.region_max_voxels = 2'000'000'000;
  config_.region_max_reply_bytes = 4ull << 30;
  StartServer();
  UploadTurnedCopies(12);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  auto reader = stub_->QueryRegion(&context, BoxRequest(-100, 100));
  const Fetched fetched = DrainChunks(*reader, static_cast<v1::RegionInfo*>(nullptr));
  EXPECT_EQ(fetched.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  // The server side stopped the build (it did not run it to its end) ...
  EXPECT_EQ(WaitForStoppedQueries(1), 1u);
  // ... and serves the next request, a small region among them.
  EXPECT_TRUE(Serves());
  EXPECT_TRUE(FetchRegion(*stub_, BoxRequest(0, 1), nullptr).status.ok());
}

TEST_F(RegionLimitsTest, ClientCancelStopsALongQuery) {
  config_.region_max_voxels = 2'000'000'000;
  config_.region_max_reply_bytes = 4ull << 30;
  StartServer();
  UploadTurnedCopies(12);
  grpc::ClientContext context;
  auto reader = stub_->QueryRegion(&context, BoxRequest(-100, 100));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  context.TryCancel();
  const Fetched fetched = DrainChunks(*reader, static_cast<v1::RegionInfo*>(nullptr));
  EXPECT_EQ(fetched.status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_EQ(WaitForStoppedQueries(1), 1u);
  EXPECT_TRUE(Serves());
}

TEST_F(RegionLimitsTest, ShutdownStopsRegionWork) {
  StartServer();
  UploadOk(Header("robot", "geb079"), geb079_);
  Coordinator& coordinator = server_->coordinator();
  coordinator.Shutdown(std::chrono::milliseconds(0));
  RegionQuery query;
  query.box =
      alignment::Box::FromCorners(Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100));
  auto region = coordinator.QueryRegion(query);
  EXPECT_EQ(region.status().code(), absl::StatusCode::kUnavailable) << region.status();
  EXPECT_EQ(coordinator.regions().stopped_queries(), 1u);
}

}  // namespace
}  // namespace atlas::server::testing
