// A file the server made for one call (e.g. a database backup being streamed to a client),
// removed when its owner goes away, however the call ends.
//
// Thread safety: not thread-safe; one owner.
#pragma once

#include <string>
#include <utility>

namespace atlas::server {

class TempFile {
 public:
  explicit TempFile(std::string path) : path_(std::move(path)) {}
  ~TempFile();  // removes the file if it is there; a failure is ignored (nothing to report to)
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace atlas::server
