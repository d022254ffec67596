// Who may call what. Bearer tokens come from the config, which keeps only their SHA-256
// digests; each grants a role. One table gives the rule of every RPC of atlas.v1.AtlasService,
// and every handler begins with Admit(): an RPC without a rule is refused, so a new RPC stays
// closed until someone decides who may call it.
//
// Thread safety: AccessPolicy is immutable after construction; thread-safe. Free functions are
// thread-safe.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace atlas::server {

enum class Role { kRobot, kAdmin };

// "robot" / "admin", and back (nullopt for any other text).
const char* RoleName(Role role);
std::optional<Role> RoleFromName(std::string_view name);

// A token as configured: who holds it, what it grants, and the digest of the token text.
struct TokenEntry {
  std::string name;          // holder, used in logs and messages; unique
  Role role = Role::kRobot;  // robot: its own submaps; admin: everything
  std::string robot_id;      // robot tokens only: the robot whose submaps the token may change
  std::string sha256_hex;    // SHA-256 of the token text, 64 hex digits
};

// Unique non-empty names and digests, 64 hex digits each, a robot_id on (and only on) robot
// tokens. INVALID_ARGUMENT naming the token by its place in the list and its name.
absl::Status ValidateTokens(const std::vector<TokenEntry>& tokens);

// SHA-256 of `text` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view text);

// What an RPC asks of its caller.
enum class Access {
  kAnyToken,  // reads: any valid token
  kOwnRobot,  // changes to submaps: a robot token of the submap's robot, or an admin token
  kAdmin,     // changes to the graph and the atlas as a whole: an admin token
};

// The rule of the RPC named `method` (as in the proto, e.g. "UploadSubmap"); nullopt: none.
std::optional<Access> AccessRuleFor(std::string_view method);
// Every RPC name the table has a rule for.
std::vector<std::string_view> MethodsWithRules();

struct Caller {
  std::string name = "anonymous";  // token name; "anonymous" when auth is off
  Role role = Role::kAdmin;        // auth off: every caller may do everything
  std::string robot_id;            // robot tokens: the robot it speaks for
};

class AccessPolicy {
 public:
  struct Params {
    bool enabled = false;            // false: no token needed, every caller is an admin
    std::vector<TokenEntry> tokens;  // accepted tokens when enabled (ValidateTokens holds)
  };
  explicit AccessPolicy(const Params& params);

  // The caller of `method`, from the value of its `authorization` metadata (nullopt: absent).
  // UNAUTHENTICATED: no token, not "Bearer <token>", or a token not in the config.
  // PERMISSION_DENIED: the method has no rule, or the token's role does not reach it.
  absl::StatusOr<Caller> Admit(std::string_view method,
                               std::optional<std::string_view> authorization) const;

  bool enabled() const { return enabled_; }

 private:
  absl::StatusOr<Caller> Authenticate(std::optional<std::string_view> authorization) const;

  bool enabled_ = false;
  std::vector<TokenEntry> tokens_;
  std::vector<std::array<unsigned char, 32>> digests_;  // SHA-256 of each token, same order
};

// OK when `caller` may change submaps of robot `robot_id` (admins may change any robot's);
// PERMISSION_DENIED naming both robots otherwise.
absl::Status CheckOwner(const Caller& caller, std::string_view robot_id);

// The robot a caller's changes are confined to: empty for admins (no confinement).
std::string_view ConfinedRobot(const Caller& caller);

}  // namespace atlas::server
