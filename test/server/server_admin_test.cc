// Admin control through a real in-process server with a real SQLite file: list, reject and pin
// edges, link submaps by hand, realign, pin an anchor; and that reads see every change at once.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
const std::string kTidyup = std::string(ATLAS_TEST_DATA_DIR) + "/fr_078_tidyup.bt";

Eigen::Matrix4d Pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t.matrix();
}

Eigen::Matrix4d MatrixOf(const v1::Matrix4& m) {
  Eigen::Matrix4d out;
  for (int i = 0; i < 16; ++i) out(i / 4, i % 4) = m.m(i);
  return out;
}

class AdminTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    StartServer();
    // Two maps of different buildings: nothing links them but what the test adds.
    UploadAndWait(Header("robot-a", "a"), ReadFileBytes(kGeb079));
    UploadAndWait(Header("robot-b", "b"), ReadFileBytes(kTidyup));
  }
  void UploadAndWait(const v1::UploadHeader& header, const std::string& bytes) {
    v1::UploadSubmapResponse response;
    const grpc::Status status = Upload(*stub_, header, bytes, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    const v1::Job job = WaitForJob(*stub_, response.job_id(), std::chrono::seconds(600));
    ASSERT_TRUE(job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED)
        << job.DebugString();
  }
  grpc::Status Link(const std::string& from, const std::string& to, const Eigen::Matrix4d& T,
                    v1::GraphEdge* edge) {
    grpc::ClientContext context;
    v1::LinkSubmapsRequest request;
    request.set_from_submap_id(from);
    request.set_to_submap_id(to);
    *request.mutable_t_from_to() = MatrixProto(T);
    return stub_->LinkSubmaps(&context, request, edge);
  }
  grpc::Status EdgeCall(bool reject, int64_t edge_id, v1::GraphEdge* edge) {
    grpc::ClientContext context;
    v1::EdgeIdRequest request;
    request.set_edge_id(edge_id);
    return reject ? stub_->RejectEdge(&context, request, edge)
                  : stub_->PinEdge(&context, request, edge);
  }
  std::vector<v1::GraphEdge> Edges(const std::string& submap_id, grpc::Status* status = nullptr) {
    grpc::ClientContext context;
    v1::ListEdgesRequest request;
    request.set_submap_id(submap_id);
    v1::ListEdgesResponse response;
    const grpc::Status result = stub_->ListEdges(&context, request, &response);
    if (status != nullptr) *status = result;
    return {response.edges().begin(), response.edges().end()};
  }
  v1::GetGraphResponse Graph() {
    grpc::ClientContext context;
    v1::GetGraphResponse graph;
    EXPECT_TRUE(stub_->GetGraph(&context, v1::GetGraphRequest(), &graph).ok());
    return graph;
  }
  static const v1::GraphNode* NodeOf(const v1::GetGraphResponse& graph, const std::string& id) {
    for (const auto& node : graph.nodes()) {
      if (node.submap_id() == id) return &node;
    }
    return nullptr;
  }
  uint64_t ComponentCount() {
    grpc::ClientContext context;
    v1::GetStatusResponse status;
    EXPECT_TRUE(stub_->GetStatus(&context, v1::GetStatusRequest(), &status).ok());
    return status.component_count();
  }
};

TEST_F(AdminTest, LinkStoresAPinnedManualEdgeThatPlacesTheSubmap) {
  ASSERT_NE(NodeOf(Graph(), "b")->component_id(), "a");
  const uint64_t components_before = ComponentCount();
  const Eigen::Matrix4d T_a_b = Pose(12.5, -3.0, 0.25, 0.7);
  v1::GraphEdge edge;
  const grpc::Status status = Link("a", "b", T_a_b, &edge);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(edge.edge_id(), 0);
  EXPECT_EQ(edge.method(), "manual");
  EXPECT_TRUE(edge.pinned());
  EXPECT_EQ(edge.status(), v1::EDGE_STATUS_ACCEPTED);
  EXPECT_EQ(edge.from_version(), 1u);
  EXPECT_EQ(edge.to_version(), 1u);
  EXPECT_GT(edge.created_unix_ms(), 0);
  EXPECT_LT((MatrixOf(edge.transform()) - T_a_b).norm(), 1e-12);

  // Reads see the link at once: graph, status and the edge lists.
  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(NodeOf(graph, "b")->component_id(), "a");
  EXPECT_LT((MatrixOf(NodeOf(graph, "b")->pose()) - T_a_b).norm(), 1e-9);
  EXPECT_EQ(ComponentCount(), components_before - 1);
  bool listed = false;
  for (const auto& e : Edges("b")) listed |= e.edge_id() == edge.edge_id();
  EXPECT_TRUE(listed);
  listed = false;
  for (const auto& e : Edges("")) listed |= e.edge_id() == edge.edge_id() && e.pinned();
  EXPECT_TRUE(listed);
  v1::SubmapInfo info;
  ASSERT_TRUE(FetchSubmap(*stub_, "b", &info).status.ok());
  EXPECT_EQ(info.component_id(), "a");
}

TEST_F(AdminTest, BadLinksNameWhatIsWrongAndStoreNothing) {
  const size_t edges_before = Edges("").size();
  v1::GraphEdge edge;
  grpc::Status status = Link("a", "nope", Pose(1, 0, 0, 0), &edge);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(status.error_message().find("to submap 'nope'"), std::string::npos)
      << status.error_message();
  status = Link("ghost", "nope", Pose(1, 0, 0, 0), &edge);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(status.error_message().find("from submap 'ghost' and to submap 'nope'"),
            std::string::npos)
      << status.error_message();
  status = Link("a", "a", Pose(1, 0, 0, 0), &edge);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("itself"), std::string::npos) << status.error_message();
  status = Link("", "b", Pose(1, 0, 0, 0), &edge);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("from_submap_id"), std::string::npos);
  Eigen::Matrix4d sheared = Pose(1, 0, 0, 0);
  sheared(0, 1) = 0.5;
  status = Link("a", "b", sheared, &edge);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("t_from_to"), std::string::npos) << status.error_message();
  {
    grpc::ClientContext context;
    v1::LinkSubmapsRequest request;  // no transform at all
    request.set_from_submap_id("a");
    request.set_to_submap_id("b");
    status = stub_->LinkSubmaps(&context, request, &edge);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(status.error_message().find("t_from_to"), std::string::npos);
  }
  EXPECT_EQ(Edges("").size(), edges_before);
  grpc::Status list_status;
  Edges("nope", &list_status);
  EXPECT_EQ(list_status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(list_status.error_message().find("'nope'"), std::string::npos);
}

TEST_F(AdminTest, ARejectedEdgeIsKeptButNeverUsed) {
  v1::GraphEdge link;
  ASSERT_TRUE(Link("a", "b", Pose(3, 0, 0, 0), &link).ok());
  ASSERT_EQ(NodeOf(Graph(), "b")->component_id(), "a");
  const uint64_t joined = ComponentCount();

  v1::GraphEdge rejected;
  const grpc::Status status = EdgeCall(/*reject=*/true, link.edge_id(), &rejected);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(rejected.edge_id(), link.edge_id());
  EXPECT_EQ(rejected.status(), v1::EDGE_STATUS_REJECTED);
  EXPECT_EQ(ComponentCount(), joined + 1);
  const v1::GetGraphResponse graph = Graph();
  EXPECT_NE(NodeOf(graph, "b")->component_id(), "a");
  bool kept = false;
  for (const auto& e : graph.edges()) {
    if (e.edge_id() == link.edge_id()) kept = e.status() == v1::EDGE_STATUS_REJECTED;
  }
  EXPECT_TRUE(kept);

  // A rejected edge cannot be pinned back into use; unknown and invalid ids say so.
  v1::GraphEdge ignored;
  EXPECT_EQ(EdgeCall(false, link.edge_id(), &ignored).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  const grpc::Status unknown = EdgeCall(true, link.edge_id() + 1000, &ignored);
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(unknown.error_message().find(std::to_string(link.edge_id() + 1000)), std::string::npos)
      << unknown.error_message();
  EXPECT_EQ(EdgeCall(true, 0, &ignored).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(EdgeCall(false, -4, &ignored).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(AdminTest, PinProtectsAGivenEdge) {
  // A robot's own word: c relative to a (the same building, shifted).
  v1::UploadHeader header = Header("robot-c", "c");
  header.mutable_pose()->mutable_relative()->set_reference_submap_id("a");
  *header.mutable_pose()->mutable_relative()->mutable_t_reference_submap() =
      MatrixProto(Pose(2, 0, 0, 0));
  UploadAndWait(header, ReadFileBytes(kGeb079));
  int64_t usable = 0;
  for (const auto& e : Edges("c")) {
    if (e.status() == v1::EDGE_STATUS_ACCEPTED || e.status() == v1::EDGE_STATUS_UNVERIFIED) {
      usable = e.edge_id();
    }
  }
  ASSERT_NE(usable, 0);
  v1::GraphEdge pinned;
  const grpc::Status status = EdgeCall(/*reject=*/false, usable, &pinned);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(pinned.pinned());
  bool in_graph = false;
  const v1::GetGraphResponse graph = Graph();
  for (const auto& e : graph.edges()) in_graph |= e.edge_id() == usable && e.pinned();
  EXPECT_TRUE(in_graph);
}

TEST_F(AdminTest, RealignQueuesARealignJob) {
  grpc::ClientContext context;
  v1::SubmapIdRequest request;
  request.set_submap_id("b");
  v1::Job job;
  const grpc::Status status = stub_->Realign(&context, request, &job);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(job.job_id(), 0u);
  EXPECT_EQ(job.kind(), v1::JOB_KIND_REALIGN);
  EXPECT_EQ(job.submap_id(), "b");
  EXPECT_EQ(job.version(), 1u);
  const v1::Job finished = WaitForJob(*stub_, job.job_id(), std::chrono::seconds(600));
  // Another building's map: the full search runs again and finds nothing to link.
  EXPECT_EQ(finished.state(), v1::JOB_STATE_DONE) << finished.DebugString();
  EXPECT_EQ(finished.kind(), v1::JOB_KIND_REALIGN);
  EXPECT_NE(finished.reason().find("full search: 0 of"), std::string::npos) << finished.reason();

  grpc::ClientContext unknown_context;
  request.set_submap_id("nope");
  const grpc::Status unknown = stub_->Realign(&unknown_context, request, &job);
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(unknown.error_message().find("'nope'"), std::string::npos);
}

TEST_F(AdminTest, SetAnchorMovesTheComponentFrame) {
  const Eigen::Matrix4d T_a_b = Pose(4, 1, 0, 0.5);
  v1::GraphEdge link;
  ASSERT_TRUE(Link("a", "b", T_a_b, &link).ok());
  grpc::ClientContext context;
  v1::SubmapIdRequest request;
  request.set_submap_id("b");
  v1::Component component;
  const grpc::Status status = stub_->SetAnchor(&context, request, &component);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(component.component_id(), "b");
  EXPECT_EQ(component.anchor_submap_id(), "b");
  EXPECT_TRUE(component.anchor_pinned());
  EXPECT_GE(component.submap_ids_size(), 2);

  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(NodeOf(graph, "a")->component_id(), "b");
  EXPECT_LT((MatrixOf(NodeOf(graph, "b")->pose()) - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_LT((MatrixOf(NodeOf(graph, "a")->pose()) - T_a_b.inverse()).norm(), 1e-9);
  bool pinned_component = false;
  for (const auto& c : graph.components())
    pinned_component |= c.anchor_pinned() && c.component_id() == "b";
  EXPECT_TRUE(pinned_component);

  grpc::ClientContext unknown_context;
  request.set_submap_id("nope");
  EXPECT_EQ(stub_->SetAnchor(&unknown_context, request, &component).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(AdminTest, DeleteIsSeenByTheNextRead) {
  v1::GraphEdge link;
  ASSERT_TRUE(Link("a", "b", Pose(3, 0, 0, 0), &link).ok());
  grpc::ClientContext context;
  v1::DeleteSubmapRequest request;
  request.set_submap_id("b");
  v1::DeleteSubmapResponse response;
  ASSERT_TRUE(stub_->DeleteSubmap(&context, request, &response).ok());
  const v1::GetGraphResponse graph = Graph();
  EXPECT_EQ(NodeOf(graph, "b"), nullptr);
  for (const auto& e : graph.edges()) EXPECT_NE(e.edge_id(), link.edge_id());
  for (const auto& e : Edges("a")) EXPECT_NE(e.edge_id(), link.edge_id());
  EXPECT_EQ(List().size(), 1u);
}

}  // namespace
}  // namespace atlas::server::testing
