// PNG files of 8-bit RGB pictures, encoded by libpng (its simplified write API, which reports
// failures as data instead of the long jumps of the classic API). Every picture atlasctl writes
// (region --png, the grid PNG, render) goes through EncodePng.
//
// Thread safety: free functions and a value type, safe to use concurrently.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace atlas::client {

struct RgbImage {
  int width = 0;                // pixels
  int height = 0;               // pixels
  std::vector<uint8_t> pixels;  // width * height * 3 bytes, row by row from the top, R G B

  RgbImage() = default;
  RgbImage(int w, int h, uint8_t r = 255, uint8_t g = 255, uint8_t b = 255);
  void Set(int x, int y, uint8_t r, uint8_t g, uint8_t b);
  const uint8_t* At(int x, int y) const {
    return &pixels[(static_cast<size_t>(y) * width + x) * 3];
  }
};

// The bytes of a PNG file (8-bit RGB, no interlace). INVALID_ARGUMENT for an image without
// pixels or whose buffer does not match its size; INTERNAL with libpng's message if it fails.
absl::StatusOr<std::string> EncodePng(const RgbImage& image);

}  // namespace atlas::client
