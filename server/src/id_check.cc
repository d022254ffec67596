#include "atlas/server/id_check.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "atlas/common/printable.h"

namespace atlas::server {

absl::Status CheckId(const std::string& id, const char* field) {
  if (id.empty()) return absl::InvalidArgumentError(absl::StrCat(field, " must not be empty"));
  if (id.size() > kMaxIdLength) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " is longer than ", kMaxIdLength, " bytes"));
  }
  for (size_t i = 0; i < id.size(); ++i) {
    if (common::IsControlChar(id[i])) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s must not contain control characters (byte 0x%02x at offset %d in '%s')", field,
          static_cast<unsigned char>(id[i]), i, common::Printable(id)));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckOptionalId(const std::string& id, const char* field) {
  return id.empty() ? absl::OkStatus() : CheckId(id, field);
}

}  // namespace atlas::server
