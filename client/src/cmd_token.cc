// atlasctl token new [--name N] [--role robot|admin] [--robot ID]: a fresh random bearer token
// and the line for atlasd's `tokens:` list, which holds only the token's SHA-256. Works offline;
// the token itself is printed once and kept nowhere.
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <array>
#include <iostream>
#include <string>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "cli_common.h"

namespace atlas::client {
namespace {

constexpr size_t kTokenBytes = 32;  // 256 random bits

struct TokenRequest {
  std::string name;
  std::string role = "robot";
  std::string robot_id;
};

absl::StatusOr<std::string> RandomHex(size_t bytes) {
  std::string random(bytes, '\0');
  if (RAND_bytes(reinterpret_cast<unsigned char*>(random.data()), static_cast<int>(bytes)) != 1) {
    return absl::UnavailableError("the OpenSSL random generator failed");
  }
  return absl::BytesToHexString(random);
}

absl::StatusOr<std::string> Sha256Hex(const std::string& text) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(text.data(), text.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1) {
    return absl::InternalError("SHA-256 failed");
  }
  return absl::BytesToHexString(
      absl::string_view(reinterpret_cast<const char*>(digest.data()), length));
}

// A YAML double-quoted scalar; control characters were refused before.
std::string YamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

bool HasControlCharacters(const std::string& text) {
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return true;
  }
  return false;
}

int RunTokenNew(TokenRequest request) {
  const bool robot = request.role == "robot";
  if (robot && request.robot_id.empty()) {
    return ReportUsage("token new", "a robot token needs --robot ID (the robot it speaks for)");
  }
  if (!robot && !request.robot_id.empty()) {
    return ReportUsage("token new", "an admin token acts for every robot: drop --robot");
  }
  if (request.name.empty()) request.name = robot ? request.robot_id : "admin";
  if (HasControlCharacters(request.name) || HasControlCharacters(request.robot_id)) {
    return ReportUsage("token new", "--name and --robot must not contain control characters");
  }
  auto token = RandomHex(kTokenBytes);
  if (!token.ok()) return ReportError("token new", token.status());
  auto digest = Sha256Hex(*token);
  if (!digest.ok()) return ReportError("token new", digest.status());
  std::cout << "token: " << *token << "\n"
            << "# add under tokens: in the atlasd config (it keeps only the SHA-256)\n"
            << "  - {name: " << YamlQuoted(request.name) << ", role: " << request.role
            << (robot ? absl::StrCat(", robot_id: ", YamlQuoted(request.robot_id)) : "")
            << ", sha256: " << *digest << "}" << std::endl;
  return kExitOk;
}

}  // namespace

void AddTokenCommand(CLI::App& app, CommandOutcome& outcome) {
  CLI::App* token = app.add_subcommand("token", "Make bearer tokens for atlasd (offline)");
  token->require_subcommand(1);
  auto request = std::make_shared<TokenRequest>();
  CLI::App* make = token->add_subcommand("new", "Print a fresh token and its atlasd config line");
  make->add_option("--name", request->name, "Holder, shown in logs (default: the robot id)");
  make->add_option("--role", request->role, "robot (its own submaps) or admin (everything)")
      ->check(CLI::IsMember({"robot", "admin"}))
      ->capture_default_str();
  make->add_option("--robot", request->robot_id, "The robot a robot token speaks for");
  make->callback([request, &outcome] { outcome.exit_code = RunTokenNew(*request); });
}

}  // namespace atlas::client
