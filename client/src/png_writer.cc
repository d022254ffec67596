#include "atlas/client/png_writer.h"

#include <png.h>

#include <cassert>

#include "absl/strings/str_cat.h"

namespace atlas::client {
namespace {

// Rows are packed (stride 0 = width * 3); a null `memory` only measures into `size`.
absl::Status WriteToMemory(png_image& png, void* memory, png_alloc_size_t& size,
                           const RgbImage& image) {
  if (png_image_write_to_memory(&png, memory, &size, 0, image.pixels.data(), 0, nullptr) == 0) {
    return absl::InternalError(absl::StrCat("libpng could not encode the picture: ", png.message));
  }
  return absl::OkStatus();
}

}  // namespace

RgbImage::RgbImage(int w, int h, uint8_t r, uint8_t g, uint8_t b) : width(w), height(h) {
  pixels.resize(static_cast<size_t>(w) * h * 3);
  for (size_t i = 0; i < pixels.size(); i += 3) {
    pixels[i] = r;
    pixels[i + 1] = g;
    pixels[i + 2] = b;
  }
}

void RgbImage::Set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
  assert(x >= 0 && x < width && y >= 0 && y < height);
  uint8_t* p = &pixels[(static_cast<size_t>(y) * width + x) * 3];
  p[0] = r;
  p[1] = g;
  p[2] = b;
}

absl::StatusOr<std::string> EncodePng(const RgbImage& image) {
  if (image.width < 1 || image.height < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("a PNG needs at least one pixel, not ", image.width, " x ", image.height));
  }
  if (image.pixels.size() != static_cast<size_t>(image.width) * image.height * 3) {
    return absl::InvalidArgumentError(absl::StrCat(
        "a ", image.width, " x ", image.height, " RGB image needs ",
        static_cast<size_t>(image.width) * image.height * 3, " bytes, not ", image.pixels.size()));
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  // The first call only measures, the second writes into a buffer of that size.
  png_alloc_size_t size = 0;
  if (absl::Status measured = WriteToMemory(png, nullptr, size, image); !measured.ok()) {
    return measured;
  }
  std::string out(size, '\0');
  if (absl::Status written = WriteToMemory(png, out.data(), size, image); !written.ok()) {
    return written;
  }
  out.resize(size);
  return out;
}

}  // namespace atlas::client
