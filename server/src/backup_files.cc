#include "atlas/server/backup_files.h"

#include <algorithm>
#include <filesystem>
#include <string_view>
#include <system_error>

#include "absl/strings/str_cat.h"

namespace atlas::server {
namespace {

namespace fs = std::filesystem;

constexpr char kCopyInfix[] = ".backup-in-progress-";

absl::Status FileError(const char* what, const fs::path& path, const std::error_code& error) {
  return absl::Status(
      absl::ErrnoToStatusCode(error.value()),
      absl::StrCat("backup copies: ", what, " '", path.string(), "': ", error.message()));
}

}  // namespace

std::string BackupCopyPath(const std::string& db_path, uint64_t number) {
  return absl::StrCat(db_path, kCopyInfix, number);
}

bool IsBackupCopyName(const std::string& db_path, const std::string& file_name) {
  const std::string prefix = absl::StrCat(fs::path(db_path).filename().string(), kCopyInfix);
  if (file_name.size() <= prefix.size() || file_name.compare(0, prefix.size(), prefix) != 0) {
    return false;
  }
  const std::string_view rest = std::string_view(file_name).substr(prefix.size());
  const size_t digits = std::min(rest.find_first_not_of("0123456789"), rest.size());
  if (digits == 0) return false;
  const std::string_view suffix = rest.substr(digits);
  for (const std::string_view allowed : {"", ".tmp", ".tmp-journal", ".tmp-wal", ".tmp-shm"}) {
    if (suffix == allowed) return true;
  }
  return false;
}

absl::StatusOr<std::vector<std::string>> RemoveStaleBackupCopies(const std::string& db_path) {
  fs::path dir = fs::path(db_path).parent_path();
  if (dir.empty()) dir = ".";
  std::vector<std::string> stale;
  std::error_code error;
  fs::directory_iterator entries(dir, error);
  if (error) return FileError("list", dir, error);
  for (const fs::directory_entry& entry : entries) {
    if (!IsBackupCopyName(db_path, entry.path().filename().string())) continue;
    if (entry.is_regular_file(error) && !error) stale.push_back(entry.path().string());
  }
  // Removed after the listing: a directory changed while it is read may skip entries.
  std::sort(stale.begin(), stale.end());
  for (const std::string& path : stale) {
    fs::remove(path, error);
    if (error) return FileError("remove", path, error);
  }
  return stale;
}

}  // namespace atlas::server
