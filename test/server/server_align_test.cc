// Alignment in the worker pool, through a real in-process server: crops of real maps uploaded
// with unknown poses are aligned and joined; a map of another building stays apart; a new
// version replaces its old edges; a realign replaces the alignment edges; shutdown during an
// alignment queues the job again for the next start.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <future>
#include <thread>

#include "atlas/alignment/box.h"
#include "atlas/alignment/octree_codec.h"
#include "atlas/alignment/octree_transform.h"
#include "atlas/storage/atlas_db.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

using alignment::Box;
using alignment::Transform;

const std::string kDataDir = ATLAS_TEST_DATA_DIR;

// T = [Rz(yaw) Ry(pitch) Rx(roll) | xyz], degrees and metres.
Transform Pose(double yaw_deg, double roll_deg, double pitch_deg, const Eigen::Vector3d& xyz) {
  const double d = M_PI / 180.0;
  return Transform(Eigen::Translation3d(xyz) *
                   Eigen::AngleAxisd(yaw_deg * d, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(pitch_deg * d, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(roll_deg * d, Eigen::Vector3d::UnitX()));
}

// The part of `map` inside `box` (map frame), moved by T_out_map, as .bt bytes.
std::string CropBytes(const octomap::OcTree& map, const Box& box, const Transform& T_out_map) {
  alignment::OctreeTransformParams crop;
  crop.crop_dst = &box;
  std::unique_ptr<octomap::OcTree> cropped =
      alignment::TransformOctree(map, Transform::Identity(), crop);
  std::unique_ptr<octomap::OcTree> moved = alignment::TransformOctree(*cropped, T_out_map);
  return alignment::EncodeOctree(*moved, alignment::OctreeFormat::kBinary);
}

// Two geb079 pieces sharing 4 m of corridor: "west" in the map frame, "east" moved by a yaw of
// 150 degrees, a tilt and a shift; and a piece of building 078 that overlaps neither.
struct Fixtures {
  std::string west, east, other_building;
  Transform T_west_east;  // the truth
};

const Fixtures& Maps() {
  static const Fixtures* fixtures = [] {
    auto* f = new Fixtures;
    const octomap::OcTree geb(kDataDir + "/geb079.bt");
    const Transform T_east_map = Pose(150.0, 3.0, -2.0, Eigen::Vector3d(5.0, -8.0, 0.3));
    f->west = CropBytes(
        geb, Box::FromCorners(Eigen::Vector3d(-8, -7.6, -0.5), Eigen::Vector3d(10, 7.5, 3.0)),
        Transform::Identity());
    f->east = CropBytes(
        geb, Box::FromCorners(Eigen::Vector3d(6, -7.6, -0.5), Eigen::Vector3d(22, 7.5, 3.0)),
        T_east_map);
    f->T_west_east = T_east_map.inverse();
    const octomap::OcTree lab(kDataDir + "/fr_078_tidyup.bt");
    f->other_building = CropBytes(
        lab, Box::FromCorners(Eigen::Vector3d(-100, -100, -100), Eigen::Vector3d(100, 100, 100)),
        Pose(40.0, 0, 0, Eigen::Vector3d(2, 1, 0)));
    return f;
  }();
  return *fixtures;
}

Transform FromProto(const v1::Matrix4& m) {
  Transform T = Transform::Identity();
  for (int i = 0; i < 16; ++i) T.matrix()(i / 4, i % 4) = m.m(i);
  return T;
}

// Every stage a job went through, as seen by a WatchJobs stream, until the job ended.
class StageWatch {
 public:
  explicit StageWatch(v1::AtlasService::Stub& stub) {
    reader_ = stub.WatchJobs(&context_, v1::WatchJobsRequest());
    v1::Job first;
    reader_->Read(&first);  // the current state comes first: the watch is live after it
  }
  ~StageWatch() { context_.TryCancel(); }
  std::vector<std::string> StagesOf(uint64_t job_id) {
    std::vector<std::string> stages;
    v1::Job job;
    while (reader_->Read(&job)) {
      if (job.job_id() != job_id) continue;
      if (stages.empty() || stages.back() != job.stage()) stages.push_back(job.stage());
      if (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED) break;
    }
    return stages;
  }

 private:
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<v1::Job>> reader_;
};

class AlignTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    config_.cores = 2;
    StartServer();
  }
  v1::Job UploadAndWait(const std::string& robot, const std::string& id, const std::string& bytes) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, Header(robot, id), bytes, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return WaitForJob(*stub_, response.job_id());
  }
  // Uploads with an unknown pose, watching the job's stages; expects `stage` among them.
  v1::Job UploadSeeingStage(const std::string& robot, const std::string& id,
                            const std::string& bytes, const std::string& stage) {
    StageWatch watch(*stub_);
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, Header(robot, id), bytes, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    const std::vector<std::string> stages = watch.StagesOf(response.job_id());
    EXPECT_NE(std::find(stages.begin(), stages.end(), stage), stages.end())
        << ::testing::PrintToString(stages);
    return WaitForJob(*stub_, response.job_id());
  }
  v1::Job UploadRelativeAndWait(const std::string& id, const std::string& bytes,
                                const std::string& reference, const Transform& T_reference_submap) {
    v1::UploadHeader header = Header("r2", id);
    header.mutable_pose()->mutable_relative()->set_reference_submap_id(reference);
    *header.mutable_pose()->mutable_relative()->mutable_t_reference_submap() =
        MatrixProto(T_reference_submap.matrix());
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, bytes, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return WaitForJob(*stub_, response.job_id());
  }
  const v1::GraphEdge* EdgeWithMethod(const v1::GetGraphResponse& graph,
                                      const std::string& method) {
    for (const auto& edge : graph.edges()) {
      if (edge.method() == method) return &edge;
    }
    return nullptr;
  }
  const v1::GraphNode* Node(const v1::GetGraphResponse& graph, const std::string& id) {
    for (const auto& node : graph.nodes()) {
      if (node.submap_id() == id) return &node;
    }
    return nullptr;
  }
  // East's pose in west's component against the truth: rotation and the error where east's
  // voxels are (its centroid), not at its frame origin.
  void ExpectEastPlacedRight(const v1::GetGraphResponse& graph) {
    const v1::GraphNode* east = Node(graph, "east");
    ASSERT_NE(east, nullptr);
    EXPECT_EQ(east->component_id(), "west");
    const Transform estimate = FromProto(east->pose());
    EXPECT_LT(alignment::RotationErrorDeg(estimate, Maps().T_west_east), 1.0);
    const Eigen::Vector3d centroid_east =
        Maps().T_west_east.inverse() * Eigen::Vector3d(14.0, 0.0, 1.2);
    EXPECT_LT((estimate * centroid_east - Maps().T_west_east * centroid_east).norm(), 0.16);
  }
};

TEST_F(AlignTest, OverlappingCropsOfUnknownPoseJoinAndAnotherBuildingStaysApart) {
  const v1::Job west = UploadAndWait("r1", "west", Maps().west);
  ASSERT_EQ(west.state(), v1::JOB_STATE_DONE) << west.reason();
  EXPECT_NE(west.reason().find("0 of 0 candidate(s) matched"), std::string::npos) << west.reason();

  const v1::Job east = UploadSeeingStage("r2", "east", Maps().east, "align 1/1 against west");
  ASSERT_EQ(east.state(), v1::JOB_STATE_DONE) << east.reason();
  EXPECT_NE(east.reason().find("1 of 1 candidate(s) matched"), std::string::npos) << east.reason();

  v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.components_size(), 1);
  ASSERT_EQ(graph.edges_size(), 1);
  const v1::GraphEdge& edge = graph.edges(0);
  EXPECT_EQ(edge.from_submap_id(), "west");
  EXPECT_EQ(edge.to_submap_id(), "east");
  EXPECT_EQ(edge.status(), v1::EDGE_STATUS_ACCEPTED);
  EXPECT_EQ(edge.method(), "default");
  EXPECT_EQ(edge.from_version(), 1u);
  EXPECT_EQ(edge.to_version(), 1u);
  EXPECT_GT(edge.scores().at("verification_score"), 0.0);
  EXPECT_GT(edge.scores().at("seconds"), 0.0);
  ExpectEastPlacedRight(graph);

  const v1::Job lab = UploadAndWait("r3", "lab", Maps().other_building);
  ASSERT_EQ(lab.state(), v1::JOB_STATE_DONE) << lab.reason();
  EXPECT_NE(lab.reason().find("0 of 2 candidate(s) matched"), std::string::npos) << lab.reason();
  graph = Graph();
  EXPECT_EQ(graph.components_size(), 2);
  EXPECT_EQ(graph.edges_size(), 1);
  EXPECT_EQ(Node(graph, "lab")->component_id(), "lab");
}

TEST_F(AlignTest, ANewVersionReplacesItsOldEdgesAndARealignReplacesTheAlignment) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(UploadAndWait("r2", "east", Maps().east).state(), v1::JOB_STATE_DONE);
  const int64_t first_edge = Graph().edges(0).edge_id();

  // Version 2 of east: the edge of version 1 is refined from its transform and written again
  // for version 2 (no full search); the old one goes.
  const v1::Job again = UploadSeeingStage("r2", "east", Maps().east, "revalidate 1/1 against west");
  ASSERT_EQ(again.state(), v1::JOB_STATE_DONE) << again.reason();
  EXPECT_NE(again.reason().find("revalidated 1 of 1 edge(s)"), std::string::npos) << again.reason();
  EXPECT_EQ(again.reason().find("full search"), std::string::npos) << again.reason();
  v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.edges_size(), 1);
  EXPECT_NE(graph.edges(0).edge_id(), first_edge);
  EXPECT_EQ(graph.edges(0).to_submap_id(), "east");
  EXPECT_EQ(graph.edges(0).to_version(), 2u);
  EXPECT_EQ(graph.edges(0).method(), "refine:default");
  EXPECT_EQ(graph.components_size(), 1);
  ExpectEastPlacedRight(graph);

  // A realign of west replaces the alignment edge by a new search's.
  const int64_t second_edge = graph.edges(0).edge_id();
  auto job = server_->coordinator().QueueJob("west", storage::JobKind::kRealign);
  ASSERT_TRUE(job.ok()) << job.status();
  const v1::Job realigned = WaitForJob(*stub_, job->job_id);
  ASSERT_EQ(realigned.state(), v1::JOB_STATE_DONE) << realigned.reason();
  EXPECT_EQ(realigned.kind(), v1::JOB_KIND_REALIGN);
  graph = Graph();
  ASSERT_EQ(graph.edges_size(), 1);
  EXPECT_NE(graph.edges(0).edge_id(), second_edge);
  EXPECT_EQ(graph.edges(0).from_submap_id(), "east");  // west was the model this time
  EXPECT_EQ(graph.components_size(), 1);
  ExpectEastPlacedRight(graph);

  EXPECT_EQ(server_->coordinator().QueueJob("nobody", storage::JobKind::kRealign).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(AlignTest, ShutdownDuringAnAlignmentQueuesTheJobAgain) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  server_.reset();
  config_.shutdown_grace_seconds = 0;  // cancel running alignments at once
  StartServer();
  v1::UploadSubmapResponse response;
  ASSERT_TRUE(Upload(*stub_, Header("r2", "east"), Maps().east, &response).ok());
  const uint64_t job_id = response.job_id();
  // Wait (bounded) until the job is aligning, then stop the server under it.
  v1::Job job;
  for (int i = 0; i < 3000 && job.stage().rfind("align ", 0) != 0; ++i) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_job_id(job_id);
    job.Clear();
    ASSERT_TRUE(stub_->GetJob(&context, request, &job).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(job.stage(), "align 1/1 against west");
  stub_.reset();
  server_->Shutdown();
  {
    auto db = storage::AtlasDb::Open(storage::AtlasDb::Params{config_.db});
    ASSERT_TRUE(db.ok()) << db.status();
    auto stored = (*db)->GetJob(job_id);
    ASSERT_TRUE(stored.ok()) << stored.status();
    EXPECT_EQ(stored->state, storage::JobState::kQueued) << stored->stage << " " << stored->reason;
    EXPECT_EQ(stored->stage, "requeued at shutdown");
    auto edges = (*db)->ListEdges();
    ASSERT_TRUE(edges.ok());
    EXPECT_TRUE(edges->empty());  // a cancelled job writes nothing
  }
  server_.reset();
  config_.shutdown_grace_seconds = 5;
  StartServer();  // the next start runs it again
  const v1::Job done = WaitForJob(*stub_, job_id);
  ASSERT_EQ(done.state(), v1::JOB_STATE_DONE) << done.reason();
  ExpectEastPlacedRight(Graph());
}

TEST_F(AlignTest, AGivenPoseIsRefinedAndSupersededByTheRefinement) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  // The robot's word: the truth off by 10 cm and 1.5 degrees.
  const Transform given = Maps().T_west_east * Pose(1.5, 0, 0, Eigen::Vector3d(0.1, -0.05, 0));
  const v1::Job east = UploadRelativeAndWait("east", Maps().east, "west", given);
  ASSERT_EQ(east.state(), v1::JOB_STATE_DONE) << east.reason();
  EXPECT_NE(east.reason().find("refine given pose against west: validated"), std::string::npos)
      << east.reason();
  const v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.edges_size(), 2);
  const v1::GraphEdge* hint = EdgeWithMethod(graph, "relative");
  const v1::GraphEdge* refined = EdgeWithMethod(graph, "refine:default");
  ASSERT_NE(hint, nullptr);
  ASSERT_NE(refined, nullptr);
  EXPECT_EQ(hint->status(), v1::EDGE_STATUS_SUPERSEDED);
  EXPECT_EQ(hint->superseded_by(), refined->edge_id());
  EXPECT_EQ(refined->status(), v1::EDGE_STATUS_ACCEPTED);
  EXPECT_EQ(refined->from_submap_id(), "west");
  EXPECT_GT(refined->scores().at("verification_score"), 0.0);
  ExpectEastPlacedRight(graph);  // placed by the refinement, not by the given pose
}

TEST_F(AlignTest, AGivenPoseThatDoesNotVerifyStaysUsableButUnverified) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  const v1::Job east = UploadRelativeAndWait("east", Maps().east, "west", Transform::Identity());
  ASSERT_EQ(east.state(), v1::JOB_STATE_DONE) << east.reason();
  EXPECT_NE(east.reason().find("refused"), std::string::npos) << east.reason();
  const v1::GetGraphResponse graph = Graph();
  ASSERT_EQ(graph.edges_size(), 1);
  EXPECT_EQ(graph.edges(0).method(), "relative");
  EXPECT_EQ(graph.edges(0).status(), v1::EDGE_STATUS_UNVERIFIED);
  EXPECT_EQ(graph.components_size(), 1);  // still the robot's word, and used
}

TEST_F(AlignTest, ARobotsLaterSubmapStartsFromItsLinkedPredecessor) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(UploadAndWait("r2", "east", Maps().east).state(), v1::JOB_STATE_DONE);
  // r2 maps on in its own frame: the next piece of the corridor, in east's frame.
  const octomap::OcTree geb(kDataDir + "/geb079.bt");
  const std::string further = CropBytes(
      geb, Box::FromCorners(Eigen::Vector3d(12, -7.6, -0.5), Eigen::Vector3d(26, 7.5, 3.0)),
      Maps().T_west_east.inverse());
  const v1::Job job = UploadSeeingStage("r2", "further", further, "refine from east");
  ASSERT_EQ(job.state(), v1::JOB_STATE_DONE) << job.reason();
  EXPECT_NE(job.reason().find("refine from east: validated"), std::string::npos) << job.reason();
  EXPECT_EQ(job.reason().find("full search"), std::string::npos) << job.reason();
  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(graph.components_size(), 1);
  const v1::GraphNode* node = Node(graph, "further");
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->component_id(), "west");
  // Same frame as east, so the same pose within tolerance.
  EXPECT_LT(alignment::RotationErrorDeg(FromProto(node->pose()), Maps().T_west_east), 1.0);
}

TEST_F(AlignTest, AnUnrelatedMapUploadedUnderADeletedIdDoesNotInheritItsEdges) {
  ASSERT_EQ(UploadAndWait("r1", "west", Maps().west).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(UploadAndWait("r2", "east", Maps().east).state(), v1::JOB_STATE_DONE);
  ASSERT_EQ(Graph().components_size(), 1);
  grpc::ClientContext context;
  v1::DeleteSubmapRequest request;
  request.set_submap_id("east");
  v1::DeleteSubmapResponse deleted;
  ASSERT_TRUE(stub_->DeleteSubmap(&context, request, &deleted).ok());
  const v1::Job lab = UploadAndWait("r2", "east", Maps().other_building);
  ASSERT_EQ(lab.state(), v1::JOB_STATE_DONE) << lab.reason();
  EXPECT_NE(lab.reason().find("0 of 1 candidate(s) matched"), std::string::npos) << lab.reason();
  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(graph.edges_size(), 0);
  EXPECT_EQ(graph.components_size(), 2);
  EXPECT_EQ(Node(graph, "east")->version(), 2u);  // versions of a deleted id are not reused
}

}  // namespace
}  // namespace atlas::server::testing
