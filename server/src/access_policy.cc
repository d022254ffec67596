#include "atlas/server/access_policy.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <cassert>
#include <map>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "atlas/common/printable.h"

namespace atlas::server {
namespace {

// The rule of every RPC. A method missing here is refused for every caller. The edge and
// anchor RPCs make up the admin control of the atlas (ListEdges included: it shows the
// rejected and pinned edges an admin works on), so they need an admin token; so does Backup,
// which hands out every robot's maps at once.
const std::map<std::string_view, Access>& AccessRules() {
  static const std::map<std::string_view, Access> rules = {
      {"UploadSubmap", Access::kOwnRobot}, {"DeleteSubmap", Access::kOwnRobot},
      {"ListSubmaps", Access::kAnyToken},  {"GetSubmap", Access::kAnyToken},
      {"QueryRegion", Access::kAnyToken},  {"GetGraph", Access::kAnyToken},
      {"GetJob", Access::kAnyToken},       {"ListJobs", Access::kAnyToken},
      {"WatchJobs", Access::kAnyToken},    {"GetStatus", Access::kAnyToken},
      {"ListEdges", Access::kAdmin},       {"RejectEdge", Access::kAdmin},
      {"PinEdge", Access::kAdmin},         {"LinkSubmaps", Access::kAdmin},
      {"Realign", Access::kAdmin},         {"SetAnchor", Access::kAdmin},
      {"Backup", Access::kAdmin},          {"QueryGrid2D", Access::kAnyToken},
  };
  return rules;
}

constexpr std::string_view kBearer = "bearer ";

// Debian's Abseil has its own string_view type, distinct from std::string_view.
absl::string_view AbslView(std::string_view text) { return {text.data(), text.size()}; }
constexpr size_t kDigestBytes = 32;

bool IsHexDigest(std::string_view text) {
  if (text.size() != 2 * kDigestBytes) return false;
  for (char c : text) {
    if (!absl::ascii_isxdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::array<unsigned char, kDigestBytes> Sha256(std::string_view text) {
  std::array<unsigned char, kDigestBytes> digest{};
  unsigned int length = 0;
  const int ok =
      EVP_Digest(text.data(), text.size(), digest.data(), &length, EVP_sha256(), nullptr);
  assert(ok == 1 && length == kDigestBytes);
  (void)ok;
  return digest;
}

std::array<unsigned char, kDigestBytes> DigestFromHex(std::string_view hex) {
  assert(IsHexDigest(hex));
  const std::string bytes = absl::HexStringToBytes(AbslView(hex));
  std::array<unsigned char, kDigestBytes> digest{};
  for (size_t i = 0; i < kDigestBytes; ++i) digest[i] = static_cast<unsigned char>(bytes[i]);
  return digest;
}

absl::Status BadToken(size_t index, const TokenEntry& token, std::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("config key 'tokens': entry ", index + 1,
                   token.name.empty() ? std::string() : absl::StrCat(" ('", token.name, "')"), ": ",
                   AbslView(why)));
}

}  // namespace

const char* RoleName(Role role) { return role == Role::kAdmin ? "admin" : "robot"; }

std::optional<Role> RoleFromName(std::string_view name) {
  if (name == "robot") return Role::kRobot;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

absl::Status ValidateTokens(const std::vector<TokenEntry>& tokens) {
  std::set<std::string> names, digests;
  for (size_t i = 0; i < tokens.size(); ++i) {
    const TokenEntry& token = tokens[i];
    if (token.name.empty()) return BadToken(i, token, "name is empty");
    if (!names.insert(token.name).second) return BadToken(i, token, "name is used twice");
    if (!IsHexDigest(token.sha256_hex)) {
      return BadToken(i, token, "sha256 must be 64 hex digits (atlasctl token new prints it)");
    }
    if (!digests.insert(absl::AsciiStrToLower(token.sha256_hex)).second) {
      return BadToken(i, token, "the same sha256 appears twice");
    }
    if (token.role == Role::kRobot && token.robot_id.empty()) {
      return BadToken(i, token, "a robot token needs robot_id");
    }
    if (token.role == Role::kAdmin && !token.robot_id.empty()) {
      return BadToken(i, token, "an admin token has no robot_id (it may act for every robot)");
    }
  }
  return absl::OkStatus();
}

std::string Sha256Hex(std::string_view text) {
  const auto digest = Sha256(text);
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
}

std::optional<Access> AccessRuleFor(std::string_view method) {
  const auto found = AccessRules().find(method);
  if (found == AccessRules().end()) return std::nullopt;
  return found->second;
}

std::vector<std::string_view> MethodsWithRules() {
  std::vector<std::string_view> methods;
  for (const auto& [method, access] : AccessRules()) methods.push_back(method);
  return methods;
}

AccessPolicy::AccessPolicy(const Params& params)
    : enabled_(params.enabled), tokens_(params.tokens) {
  assert(ValidateTokens(tokens_).ok());
  for (const TokenEntry& token : tokens_) digests_.push_back(DigestFromHex(token.sha256_hex));
}

absl::StatusOr<Caller> AccessPolicy::Authenticate(
    std::optional<std::string_view> authorization) const {
  if (!authorization) {
    return absl::UnauthenticatedError(
        "no token: send metadata 'authorization: Bearer <token>' (atlasctl --token)");
  }
  if (authorization->size() <= kBearer.size() ||
      !absl::StartsWithIgnoreCase(AbslView(*authorization), AbslView(kBearer))) {
    return absl::UnauthenticatedError("the authorization metadata is not 'Bearer <token>'");
  }
  const auto presented = Sha256(authorization->substr(kBearer.size()));
  // Every digest is compared, in constant time, so the timing tells nothing about which one
  // came close.
  std::optional<size_t> match;
  for (size_t i = 0; i < digests_.size(); ++i) {
    if (CRYPTO_memcmp(presented.data(), digests_[i].data(), kDigestBytes) == 0) match = i;
  }
  if (!match) return absl::UnauthenticatedError("unknown token");
  const TokenEntry& token = tokens_[*match];
  return Caller{token.name, token.role, token.robot_id};
}

absl::StatusOr<Caller> AccessPolicy::Admit(std::string_view method,
                                           std::optional<std::string_view> authorization) const {
  const std::optional<Access> rule = AccessRuleFor(method);
  if (!rule) {
    return absl::PermissionDeniedError(
        absl::StrCat("RPC ", AbslView(method), " has no access rule"));
  }
  if (!enabled_) return Caller{};
  auto caller = Authenticate(authorization);
  if (!caller.ok()) return caller.status();
  if (*rule == Access::kAdmin && caller->role != Role::kAdmin) {
    return absl::PermissionDeniedError(absl::StrCat(
        AbslView(method), " needs an admin token; token '", caller->name, "' is a robot token"));
  }
  return caller;
}

absl::Status CheckOwner(const Caller& caller, std::string_view robot_id) {
  if (caller.role == Role::kAdmin || caller.robot_id == robot_id) return absl::OkStatus();
  return absl::PermissionDeniedError(
      absl::StrCat("token '", caller.name, "' may change only robot '", caller.robot_id,
                   "''s submaps, not robot '", common::Printable(robot_id), "''s"));
}

std::string_view ConfinedRobot(const Caller& caller) {
  return caller.role == Role::kAdmin ? std::string_view() : std::string_view(caller.robot_id);
}

}  // namespace atlas::server
