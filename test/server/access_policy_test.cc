#include "atlas/server/access_policy.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "atlas/v1/atlas.pb.h"

namespace atlas::server {
namespace {

constexpr const char* kRobotToken = "robot-one-secret";
constexpr const char* kAdminToken = "admin-secret";

AccessPolicy::Params TwoTokens() {
  AccessPolicy::Params params;
  params.enabled = true;
  params.tokens = {{"r1", Role::kRobot, "robot-1", Sha256Hex(kRobotToken)},
                   {"boss", Role::kAdmin, "", Sha256Hex(kAdminToken)}};
  return params;
}

std::string Bearer(const std::string& token) { return "Bearer " + token; }

TEST(AccessPolicyTest, Sha256MatchesTheStandardVector) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

// The table and the service must name the same RPCs: a new RPC without a rule is caught here
// (and refused at run time), a rule for a vanished RPC too.
TEST(AccessPolicyTest, EveryRpcOfTheServiceHasARuleAndEveryRuleAnRpc) {
  const google::protobuf::ServiceDescriptor* service =
      v1::UploadSubmapRequest::descriptor()->file()->FindServiceByName("AtlasService");
  ASSERT_NE(service, nullptr);
  std::set<std::string> rpcs;
  for (int i = 0; i < service->method_count(); ++i) {
    rpcs.insert(service->method(i)->name());
    EXPECT_TRUE(AccessRuleFor(service->method(i)->name()).has_value())
        << "RPC " << service->method(i)->name() << " has no access rule";
  }
  for (std::string_view method : MethodsWithRules()) {
    EXPECT_EQ(rpcs.count(std::string(method)), 1u) << "rule for unknown RPC " << method;
  }
}

TEST(AccessPolicyTest, AuthOffAdmitsAnyoneAsAdminButOnlyToRpcsWithRules) {
  const AccessPolicy policy(AccessPolicy::Params{});
  auto caller = policy.Admit("SetAnchor", std::nullopt);
  ASSERT_TRUE(caller.ok()) << caller.status();
  EXPECT_EQ(caller->role, Role::kAdmin);
  EXPECT_EQ(ConfinedRobot(*caller), "");
  EXPECT_EQ(policy.Admit("NoSuchRpc", std::nullopt).status().code(),
            absl::StatusCode::kPermissionDenied);
}

TEST(AccessPolicyTest, MissingMalformedOrUnknownTokensAreUnauthenticated) {
  const AccessPolicy policy(TwoTokens());
  for (const std::optional<std::string>& header :
       {std::optional<std::string>(), std::optional<std::string>(kRobotToken),
        std::optional<std::string>("Bearer "), std::optional<std::string>("Basic abc"),
        std::optional<std::string>(Bearer("robot-one-secreT")),
        std::optional<std::string>(Bearer(Sha256Hex(kRobotToken)))}) {
    auto caller = policy.Admit("ListSubmaps", header);
    EXPECT_EQ(caller.status().code(), absl::StatusCode::kUnauthenticated)
        << (header ? *header : "(none)");
  }
}

TEST(AccessPolicyTest, RobotTokensReadAndChangeOnlyTheirOwnRobot) {
  const AccessPolicy policy(TwoTokens());
  auto robot = policy.Admit("QueryRegion", Bearer(kRobotToken));
  ASSERT_TRUE(robot.ok()) << robot.status();
  EXPECT_EQ(robot->name, "r1");
  EXPECT_EQ(robot->robot_id, "robot-1");
  EXPECT_EQ(ConfinedRobot(*robot), "robot-1");
  EXPECT_TRUE(CheckOwner(*robot, "robot-1").ok());
  const absl::Status other = CheckOwner(*robot, "robot-2");
  EXPECT_EQ(other.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(other.message().find("robot-2"), std::string_view::npos) << other;
  EXPECT_TRUE(policy.Admit("UploadSubmap", "bearer " + std::string(kRobotToken)).ok());
  for (const char* admin_rpc :
       {"ListEdges", "RejectEdge", "PinEdge", "LinkSubmaps", "Realign", "SetAnchor"}) {
    EXPECT_EQ(policy.Admit(admin_rpc, Bearer(kRobotToken)).status().code(),
              absl::StatusCode::kPermissionDenied)
        << admin_rpc;
  }
}

TEST(AccessPolicyTest, AdminTokensReachEverything) {
  const AccessPolicy policy(TwoTokens());
  for (std::string_view method : MethodsWithRules()) {
    auto admin = policy.Admit(method, Bearer(kAdminToken));
    ASSERT_TRUE(admin.ok()) << method << ": " << admin.status();
    EXPECT_EQ(admin->role, Role::kAdmin);
  }
  auto admin = policy.Admit("DeleteSubmap", Bearer(kAdminToken));
  ASSERT_TRUE(admin.ok());
  EXPECT_TRUE(CheckOwner(*admin, "robot-2").ok());
  EXPECT_EQ(ConfinedRobot(*admin), "");
}

TEST(AccessPolicyTest, ValidateTokensNamesTheBadEntry) {
  const std::string digest = Sha256Hex("x");
  struct Case {
    std::vector<TokenEntry> tokens;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{{"", Role::kAdmin, "", digest}}, "name is empty"},
      {{{"a", Role::kAdmin, "", "abc"}}, "64 hex digits"},
      {{{"a", Role::kAdmin, "", std::string(64, 'g')}}, "64 hex digits"},
      {{{"a", Role::kRobot, "", digest}}, "needs robot_id"},
      {{{"a", Role::kAdmin, "r", digest}}, "has no robot_id"},
      {{{"a", Role::kAdmin, "", digest}, {"a", Role::kAdmin, "", Sha256Hex("y")}}, "twice"},
      {{{"a", Role::kAdmin, "", digest}, {"b", Role::kRobot, "r", digest}}, "twice"},
  };
  for (const Case& c : cases) {
    const absl::Status status = ValidateTokens(c.tokens);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.expected;
    EXPECT_NE(status.message().find(c.expected), std::string_view::npos) << status;
  }
  EXPECT_TRUE(ValidateTokens(TwoTokens().tokens).ok());
}

}  // namespace
}  // namespace atlas::server
