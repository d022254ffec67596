#include "atlas/server/temp_file.h"

#include <filesystem>
#include <system_error>

namespace atlas::server {

TempFile::~TempFile() {
  std::error_code ignored;
  std::filesystem::remove(path_, ignored);
}

}  // namespace atlas::server
