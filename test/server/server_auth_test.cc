// Tokens and roles over real gRPC: an in-process AtlasServer with auth on, on 127.0.0.1:0,
// called through atlas_client (which sends the token) and through the generic stub (every RPC
// of the service, by name).
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "atlas/client/atlas_client.h"
#include "atlas/server/access_policy.h"
#include "server_fixture.h"

namespace atlas::server::testing {
namespace {

const std::string kGeb079 = std::string(ATLAS_TEST_DATA_DIR) + "/geb079.bt";
constexpr const char* kRobot1Token = "token-of-robot-1";
constexpr const char* kRobot2Token = "token-of-robot-2";
constexpr const char* kAdminToken = "token-of-the-admin";

class ServerAuthTest : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    config_.auth = true;
    config_.tokens = {{"r1", Role::kRobot, "robot-1", Sha256Hex(kRobot1Token)},
                      {"r2", Role::kRobot, "robot-2", Sha256Hex(kRobot2Token)},
                      {"admin", Role::kAdmin, "", Sha256Hex(kAdminToken)}};
    StartServer();
    ASSERT_NE(server_, nullptr);
    map_bytes_ = ReadFileBytes(kGeb079);
    ASSERT_FALSE(map_bytes_.empty());
  }

  client::AtlasClient Client(const std::string& token) {
    client::AtlasClientParams params;
    params.target = server_->address();
    params.rpc_timeout_seconds = 60;
    params.token = token;
    return client::AtlasClient(params);
  }

  absl::StatusOr<v1::UploadSubmapResponse> UploadAs(const std::string& token,
                                                    const std::string& robot,
                                                    const std::string& submap) {
    std::istringstream octree(map_bytes_);
    return Client(token).UploadSubmap(Header(robot, submap), octree);
  }

  // Calls `method` by name with an empty request; `token` empty = no authorization metadata.
  grpc::Status CallByName(const std::string& method, const std::string& token) {
    grpc::GenericStub generic(channel_);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    grpc::CompletionQueue queue;
    grpc::Slice empty_message(std::string{});  // every request message encodes empty
    grpc::ByteBuffer request(&empty_message, 1), response;
    auto call =
        generic.PrepareUnaryCall(&context, "/atlas.v1.AtlasService/" + method, request, &queue);
    call->StartCall();
    grpc::Status status;
    call->Finish(&response, &status, reinterpret_cast<void*>(1));
    void* tag = nullptr;
    bool ok = false;
    EXPECT_TRUE(queue.Next(&tag, &ok));
    queue.Shutdown();
    while (queue.Next(&tag, &ok)) {
    }
    return status;
  }

  std::string map_bytes_;
};

TEST_F(ServerAuthTest, CallsWithoutAValidTokenAreUnauthenticated) {
  EXPECT_EQ(Client("").ListSubmaps("").status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(Client("not-a-token").GetStatus().status().code(), absl::StatusCode::kUnauthenticated);
  const auto upload = UploadAs("", "robot-1", "s1");
  EXPECT_EQ(upload.status().code(), absl::StatusCode::kUnauthenticated);
  auto listed = Client(kAdminToken).ListSubmaps("");
  ASSERT_TRUE(listed.ok()) << listed.status();
  EXPECT_TRUE(listed->empty()) << "a refused upload stored something";
  // The health service stays open: probes carry no token.
  auto health = Client("").CheckHealth();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, client::HealthState::kServing);
}

TEST_F(ServerAuthTest, RobotsChangeOnlyTheirOwnSubmapsAndReadEverything) {
  auto own = UploadAs(kRobot1Token, "robot-1", "r1-a");
  ASSERT_TRUE(own.ok()) << own.status();
  EXPECT_EQ(own->version(), 1u);
  ASSERT_TRUE(UploadAs(kRobot2Token, "robot-2", "r2-a").ok());

  // Uploading in another robot's name, or a new version of its submap, is refused.
  EXPECT_EQ(UploadAs(kRobot1Token, "robot-2", "r1-b").status().code(),
            absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(UploadAs(kRobot1Token, "robot-2", "r2-a").status().code(),
            absl::StatusCode::kPermissionDenied);
  // A submap id stays with the robot that first uploaded it, whoever's token is used.
  EXPECT_EQ(UploadAs(kRobot1Token, "robot-1", "r2-a").status().code(),
            absl::StatusCode::kAlreadyExists);
  auto again = UploadAs(kRobot1Token, "robot-1", "r1-a");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->version(), 2u);

  auto robot1 = Client(kRobot1Token);
  const auto foreign_delete = robot1.DeleteSubmap("r2-a");
  EXPECT_EQ(foreign_delete.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(foreign_delete.status().message().find("robot-2"), std::string::npos)
      << foreign_delete.status();
  auto listed = robot1.ListSubmaps("");
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 2u) << "robot 2's submap must survive robot 1's delete";
  std::ostringstream fetched;
  ASSERT_TRUE(robot1.GetSubmap("r2-a", 0, fetched).ok());
  EXPECT_EQ(fetched.str(), map_bytes_);

  auto own_delete = robot1.DeleteSubmap("r1-a");
  ASSERT_TRUE(own_delete.ok()) << own_delete.status();
  EXPECT_EQ(own_delete->deleted_versions(), 2u);
  EXPECT_EQ(robot1.DeleteSubmap("r1-a").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ServerAuthTest, AdminsChangeAnyRobotsSubmaps) {
  ASSERT_TRUE(UploadAs(kRobot2Token, "robot-2", "r2-a").ok());
  ASSERT_TRUE(UploadAs(kAdminToken, "robot-3", "r3-a").ok());
  auto admin = Client(kAdminToken);
  auto deleted = admin.DeleteSubmap("r2-a");
  ASSERT_TRUE(deleted.ok()) << deleted.status();
  EXPECT_EQ(deleted->deleted_versions(), 1u);
  auto listed = admin.ListSubmaps("");
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 1u);
  EXPECT_EQ((*listed)[0].robot_id(), "robot-3");
}

// WatchJobs runs on the callback API, apart from the other handlers: a refused watch must end
// with the refusal before it sends any job, and an admitted one must stream.
TEST_F(ServerAuthTest, WatchJobsIsRefusedWithoutATokenAndStreamsWithOne) {
  auto uploaded = UploadAs(kRobot1Token, "robot-1", "r1-a");
  ASSERT_TRUE(uploaded.ok()) << uploaded.status();
  const auto watch = [&](const std::string& token, std::vector<uint64_t>* job_ids) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    v1::WatchJobsRequest request;
    request.set_job_id(uploaded->job_id());
    auto reader = stub_->WatchJobs(&context, request);
    v1::Job job;
    while (reader->Read(&job)) {
      job_ids->push_back(job.job_id());
      if (job.state() == v1::JOB_STATE_DONE || job.state() == v1::JOB_STATE_FAILED) {
        context.TryCancel();
      }
    }
    return reader->Finish();
  };
  for (const std::string& token : {std::string(), std::string("not-a-token")}) {
    std::vector<uint64_t> job_ids;
    const grpc::Status refused = watch(token, &job_ids);
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAUTHENTICATED) << refused.error_message();
    EXPECT_TRUE(job_ids.empty()) << "a refused watcher was sent jobs";
  }
  std::vector<uint64_t> job_ids;
  const grpc::Status admitted = watch(kRobot2Token, &job_ids);
  EXPECT_EQ(admitted.error_code(), grpc::StatusCode::CANCELLED) << admitted.error_message();
  ASSERT_FALSE(job_ids.empty());
  EXPECT_EQ(job_ids.front(), uploaded->job_id());
}

// Every RPC the service declares, called by name: without a token it must be refused before
// any work (a handler that skipped Admit would answer the empty request instead), and a robot
// must not reach the admin RPCs. UNIMPLEMENTED means no handler exists, so nothing is served.
TEST_F(ServerAuthTest, EveryRpcChecksTheTokenAndItsRule) {
  const google::protobuf::ServiceDescriptor* service =
      v1::UploadSubmapRequest::descriptor()->file()->FindServiceByName("AtlasService");
  ASSERT_NE(service, nullptr);
  int guarded = 0;
  for (int i = 0; i < service->method_count(); ++i) {
    const std::string method = service->method(i)->name();
    const grpc::Status anonymous = CallByName(method, "");
    if (anonymous.error_code() == grpc::StatusCode::UNIMPLEMENTED) continue;
    ++guarded;
    EXPECT_EQ(anonymous.error_code(), grpc::StatusCode::UNAUTHENTICATED)
        << method << ": " << anonymous.error_message();
    if (AccessRuleFor(method) == Access::kAdmin) {
      const grpc::Status robot = CallByName(method, kRobot1Token);
      EXPECT_EQ(robot.error_code(), grpc::StatusCode::PERMISSION_DENIED)
          << method << ": " << robot.error_message();
      const grpc::Status admin = CallByName(method, kAdminToken);
      EXPECT_NE(admin.error_code(), grpc::StatusCode::PERMISSION_DENIED) << method;
      EXPECT_NE(admin.error_code(), grpc::StatusCode::UNAUTHENTICATED) << method;
    }
  }
  EXPECT_EQ(guarded, service->method_count()) << "every RPC the service declares is served";
}

}  // namespace
}  // namespace atlas::server::testing
