// The normal flow through a real in-process server: upload, jobs, graph, region, delete, health.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <future>

#include "atlas/alignment/octree_codec.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
// Another building: aligned against geb079, it matches nothing and stays apart.
const std::string kFr078 = std::string(ATLAS_TEST_DATA_DIR) + "/fr_078_tidyup.bt";

Eigen::Matrix4d Shift(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t.matrix();
}

class FlowTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    StartServer();
    octree_ = ReadFileBytes(kGeb079);
  }
  uint64_t UploadOk(const v1::UploadHeader& header) { return UploadOk(header, octree_); }
  uint64_t UploadOk(const v1::UploadHeader& header, const std::string& octree) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, octree, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    EXPECT_NE(response.job_id(), 0u);
    return response.job_id();
  }
  v1::UploadHeader Relative(const std::string& id, const std::string& reference,
                            const Eigen::Matrix4d& T_reference_submap) {
    v1::UploadHeader header = Header("robot-b", id);
    header.mutable_pose()->mutable_relative()->set_reference_submap_id(reference);
    *header.mutable_pose()->mutable_relative()->mutable_t_reference_submap() =
        MatrixProto(T_reference_submap);
    return header;
  }
  std::string octree_;
};

TEST_F(FlowTest, GetSubmapReturnsTheStoredBytesUnchanged) {
  v1::UploadSubmapResponse response;
  // Odd chunk size so the stored blob is reassembled from many pieces.
  ASSERT_TRUE(Upload(*stub_, Header("robot", "geb"), octree_, &response, 77777).ok());
  EXPECT_EQ(response.version(), 1u);
  v1::SubmapInfo info;
  const Fetched fetched = FetchSubmap(*stub_, "geb", &info);
  ASSERT_TRUE(fetched.status.ok()) << fetched.status.error_message();
  EXPECT_EQ(fetched.bytes.size(), octree_.size());
  EXPECT_TRUE(fetched.bytes == octree_);
  EXPECT_EQ(info.submap_id(), "geb");
  EXPECT_EQ(info.robot_id(), "robot");
  EXPECT_EQ(info.byte_size(), octree_.size());
  EXPECT_GT(info.node_count(), 1000u);
  EXPECT_GT(info.resolution(), 0.0);
  EXPECT_LT(info.bounding_box().min().x(), info.bounding_box().max().x());
  EXPECT_EQ(info.format(), v1::OCTREE_FORMAT_BT);
}

TEST_F(FlowTest, WatchJobsSeesAJobMoveToDone) {
  const uint64_t first = UploadOk(Header("robot", "first"));
  ASSERT_EQ(WaitForJob(*stub_, first).state(), v1::JOB_STATE_DONE);

  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto reader = stub_->WatchJobs(&context, v1::WatchJobsRequest());
  v1::Job job;
  // The current state comes first: once it is read, the watch is live.
  ASSERT_TRUE(reader->Read(&job));
  EXPECT_EQ(job.job_id(), first);
  EXPECT_EQ(job.state(), v1::JOB_STATE_DONE);

  const uint64_t second = UploadOk(Header("robot", "second"));
  std::vector<v1::JobState> states;
  std::string outcome;
  while (reader->Read(&job)) {
    if (job.job_id() != second) continue;
    states.push_back(job.state());
    if (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED) {
      outcome = job.reason();
      break;
    }
  }
  context.TryCancel();
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), v1::JOB_STATE_DONE);
  EXPECT_GE(states.size(), 2u);  // it was seen before it was done
  EXPECT_EQ(states.front(), v1::JOB_STATE_QUEUED);
  EXPECT_NE(outcome.find("full search: "), std::string::npos) << outcome;
}

TEST_F(FlowTest, RelativeHintsBuildTheGraphAndRegionsUseIt) {
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Header("robot-a", "a"))).state(), v1::JOB_STATE_DONE);
  // 40 m above: no overlap, so the refinement refuses and the robot's word stays, flagged.
  const Eigen::Matrix4d T_a_b = Shift(30.0, 0, 40.0);
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Relative("b", "a", T_a_b))).state(), v1::JOB_STATE_DONE);
  const v1::Job c = WaitForJob(*stub_, UploadOk(Header("robot-c", "c"), ReadFileBytes(kFr078)),
                               std::chrono::seconds(300));
  ASSERT_EQ(c.state(), v1::JOB_STATE_DONE) << c.reason();

  const v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.nodes_size(), 3);
  ASSERT_EQ(graph.edges_size(), 1);
  EXPECT_EQ(graph.edges(0).from_submap_id(), "a");
  EXPECT_EQ(graph.edges(0).to_submap_id(), "b");
  EXPECT_EQ(graph.edges(0).method(), "relative");
  EXPECT_EQ(graph.edges(0).status(), v1::EDGE_STATUS_UNVERIFIED);
  ASSERT_EQ(graph.components_size(), 2);
  EXPECT_EQ(graph.components(0).anchor_submap_id(), "a");
  EXPECT_EQ(graph.components(0).submap_ids_size(), 2);
  for (const auto& node : graph.nodes()) {
    if (node.submap_id() == "b") {
      EXPECT_EQ(node.component_id(), "a");
      EXPECT_NEAR(node.pose().m(3), 30.0, 1e-9);
      EXPECT_NEAR(node.pose().m(11), 40.0, 1e-9);
    }
    if (node.submap_id() == "c") {
      EXPECT_EQ(node.component_id(), "c");
    }
  }
  EXPECT_NE(graph.dot().find("s0 -> s1 [label=\"#"), std::string::npos) << graph.dot();

  // Read the box's extent from the stored bounds of a.
  v1::SubmapInfo info;
  ASSERT_TRUE(FetchSubmap(*stub_, "a", &info).status.ok());
  v1::QueryRegionRequest request;
  *request.mutable_box() = info.bounding_box();
  request.mutable_box()->mutable_max()->set_x(info.bounding_box().max().x() + 30.0);
  request.mutable_box()->mutable_max()->set_z(info.bounding_box().max().z() + 40.0);
  v1::RegionInfo region;
  const Fetched merged = FetchRegion(*stub_, request, &region);  // default: largest component
  ASSERT_TRUE(merged.status.ok()) << merged.status.error_message();
  EXPECT_EQ(region.reference_submap_id(), "a");
  EXPECT_EQ(region.component_id(), "a");
  EXPECT_EQ(region.submap_ids_size(), 2);
  EXPECT_EQ(region.total_bytes(), merged.bytes.size());
  auto tree = alignment::DecodeOctree(merged.bytes, alignment::OctreeFormat::kBinary);
  ASSERT_TRUE(tree.ok()) << tree.status();
  EXPECT_GT((*tree)->size(), 1000u);
  EXPECT_EQ((*tree)->size(), region.node_count());

  // A box in c's frame merges c alone; a box beside everything merges nothing.
  request.set_reference_submap_id("c");
  const Fetched alone = FetchRegion(*stub_, request, &region);
  ASSERT_TRUE(alone.status.ok()) << alone.status.error_message();
  EXPECT_EQ(region.component_id(), "c");
  EXPECT_EQ(region.submap_ids_size(), 1);
  request.mutable_box()->mutable_min()->set_z(1000);
  request.mutable_box()->mutable_max()->set_z(1001);
  const Fetched empty = FetchRegion(*stub_, request, &region);
  ASSERT_TRUE(empty.status.ok()) << empty.status.error_message();
  EXPECT_EQ(region.submap_ids_size(), 0);
  EXPECT_EQ(region.node_count(), 0u);
  EXPECT_GT(region.resolution(), 0.0);
}

TEST_F(FlowTest, RepeatedRegionQueryFromPlacedSubmapsGivesTheSameMap) {
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Header("robot-a", "a"))).state(), v1::JOB_STATE_DONE);
  const Eigen::Matrix4d T_a_b = Shift(3.0, 1.0, 0.0, 0.3);  // rotated: resampled when cold
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Relative("b", "a", T_a_b))).state(), v1::JOB_STATE_DONE);

  v1::QueryRegionRequest request;
  request.mutable_box()->mutable_min()->set_x(-4.0);
  request.mutable_box()->mutable_min()->set_y(-4.0);
  request.mutable_box()->mutable_min()->set_z(-0.5);
  request.mutable_box()->mutable_max()->set_x(6.0);
  request.mutable_box()->mutable_max()->set_y(4.0);
  request.mutable_box()->mutable_max()->set_z(2.5);
  v1::RegionInfo cold_info;
  const Fetched cold = FetchRegion(*stub_, request, &cold_info);
  ASSERT_TRUE(cold.status.ok()) << cold.status.error_message();
  server_->coordinator().regions().WaitForPlacements();
  const uint64_t entries_before = server_->coordinator().cache().entries();
  EXPECT_GE(entries_before, 4u);  // two decoded submaps + two placed ones

  v1::RegionInfo warm_info;
  const Fetched warm = FetchRegion(*stub_, request, &warm_info);
  ASSERT_TRUE(warm.status.ok()) << warm.status.error_message();
  auto cold_tree = alignment::DecodeOctree(cold.bytes, alignment::OctreeFormat::kBinary);
  auto warm_tree = alignment::DecodeOctree(warm.bytes, alignment::OctreeFormat::kBinary);
  ASSERT_TRUE(cold_tree.ok() && warm_tree.ok());
  // The same voxels either way: compare occupancy class of every leaf of both, at full depth.
  size_t compared = 0, differing = 0;
  for (auto it = (*cold_tree)->begin_leafs(), end = (*cold_tree)->end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* other = (*warm_tree)->search(it.getCoordinate());
    ++compared;
    if (other == nullptr ||
        (*cold_tree)->isNodeOccupied(*it) != (*warm_tree)->isNodeOccupied(other)) {
      ++differing;
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(server_->coordinator().cache().entries(), entries_before);  // nothing new to place
}

TEST_F(FlowTest, OdometryChainLinksConsecutiveSubmapsOfOneRobot) {
  const Eigen::Matrix4d T_odom_1 = Shift(1, 2, 0, 0.3);
  const Eigen::Matrix4d T_odom_2 = Shift(5, -1, 40, 1.1);  // no overlap: stays unverified
  for (const auto& [id, pose] : {std::make_pair("o1", T_odom_1), std::make_pair("o2", T_odom_2)}) {
    v1::UploadHeader header = Header("robot-o", id);
    *header.mutable_pose()->mutable_odometry()->mutable_t_odom_submap() = MatrixProto(pose);
    ASSERT_EQ(WaitForJob(*stub_, UploadOk(header)).state(), v1::JOB_STATE_DONE);
  }
  const v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.edges_size(), 1);
  EXPECT_EQ(graph.edges(0).method(), "odometry");
  EXPECT_EQ(graph.edges(0).from_submap_id(), "o1");
  const Eigen::Matrix4d expected =
      (Eigen::Isometry3d(T_odom_1).inverse() * Eigen::Isometry3d(T_odom_2)).matrix();
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(graph.edges(0).transform().m(i), expected(i / 4, i % 4), 1e-9);
  }
  EXPECT_EQ(graph.components_size(), 1);
}

TEST_F(FlowTest, ReuploadIsANewVersionAndReplacesItsHintEdges) {
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Header("robot-a", "a"))).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Relative("b", "a", Shift(0, 0, 40)))).state(),
            v1::JOB_STATE_DONE);
  v1::UploadSubmapResponse response;
  ASSERT_TRUE(Upload(*stub_, Relative("b", "a", Shift(0, 0, 50)), octree_, &response).ok());
  EXPECT_EQ(response.version(), 2u);
  ASSERT_EQ(WaitForJob(*stub_, response.job_id()).state(), v1::JOB_STATE_DONE);
  const v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.edges_size(), 1);  // the old hint edge was replaced, not kept beside
  EXPECT_NEAR(graph.edges(0).transform().m(11), 50.0, 1e-9);
  const auto submaps = List();
  ASSERT_EQ(submaps.size(), 2u);
  for (const auto& info : submaps) {
    if (info.submap_id() == "b") {
      EXPECT_EQ(info.version(), 2u);
    }
  }
}

TEST_F(FlowTest, DeleteRemovesTheSubmapAndItsEdges) {
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Header("robot-a", "a"))).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Relative("b", "a", Shift(0, 0, 40)))).state(),
            v1::JOB_STATE_DONE);
  grpc::ClientContext context;
  v1::DeleteSubmapRequest request;
  request.set_submap_id("a");
  v1::DeleteSubmapResponse response;
  ASSERT_TRUE(stub_->DeleteSubmap(&context, request, &response).ok());
  EXPECT_EQ(response.deleted_versions(), 1u);
  EXPECT_EQ(response.deleted_edges(), 1u);
  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(graph.nodes_size(), 1);
  EXPECT_EQ(graph.edges_size(), 0);
  EXPECT_EQ(FetchSubmap(*stub_, "a", nullptr).status.error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(FlowTest, StatusAndHealth) {
  ASSERT_EQ(WaitForJob(*stub_, UploadOk(Header("robot-a", "a"))).state(), v1::JOB_STATE_DONE);
  {
    grpc::ClientContext context;
    v1::GetStatusResponse status;
    ASSERT_TRUE(stub_->GetStatus(&context, v1::GetStatusRequest(), &status).ok());
    EXPECT_EQ(status.submap_count(), 1u);
    EXPECT_EQ(status.component_count(), 1u);
    EXPECT_EQ(status.worker_threads(), 2u);
    EXPECT_GT(status.cache_bytes(), 0u);  // the upload's decoded tree is cached
    EXPECT_EQ(status.cache_capacity_bytes(), config_.cache_bytes);
    EXPECT_GT(status.prepared_cache_bytes(), 0u);  // the job prepared the upload for alignment
    EXPECT_EQ(status.threads_per_alignment(),
              static_cast<uint32_t>(config_.align.threads_per_alignment));
    EXPECT_FALSE(status.version().empty());
  }
  // grpc.health.v1.Health/Check with an empty request (all services): SERVING is "08 01".
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  grpc::Slice empty("");
  grpc::ByteBuffer request(&empty, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status status) { done.set_value(status); });
  auto future = done.get_future();
  ASSERT_EQ(future.wait_for(std::chrono::seconds(30)), std::future_status::ready);
  ASSERT_TRUE(future.get().ok());
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(response.Dump(&slices).ok());
  std::string bytes;
  for (const auto& slice : slices)
    bytes += slice.begin() == nullptr
                 ? ""
                 : std::string(reinterpret_cast<const char*>(slice.begin()), slice.size());
  EXPECT_EQ(bytes, std::string("\x08\x01", 2));
}

}  // namespace
}  // namespace atlas::server::testing
