#include "atlas/client/png_writer.h"

#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace atlas::client {
namespace {

struct Decoded {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
};

// Reads a PNG file back with libpng, as any viewer would, converted to 8-bit RGB.
Decoded DecodeWithLibpng(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Decoded out;
  if (png_image_begin_read_from_file(&png, path.c_str()) == 0) {
    ADD_FAILURE() << "libpng cannot read " << path << ": " << png.message;
    return out;
  }
  png.format = PNG_FORMAT_RGB;
  out.rgb.resize(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, out.rgb.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << "libpng cannot decode " << path << ": " << png.message;
    return out;
  }
  out.width = static_cast<int>(png.width);
  out.height = static_cast<int>(png.height);
  return out;
}

std::string WriteTemp(const std::string& bytes, const std::string& name) {
  const std::string path =
      (std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".png"))
          .string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(EncodePng, FileDecodesBackToTheSamePixels) {
  RgbImage image(37, 11, 255, 255, 255);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      image.Set(x, y, static_cast<uint8_t>(x * 7), static_cast<uint8_t>(y * 23),
                static_cast<uint8_t>((x * y) % 256));
    }
  }
  absl::StatusOr<std::string> png = EncodePng(image);
  ASSERT_TRUE(png.ok()) << png.status();
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const std::string path = WriteTemp(*png, "png_writer_test");
  const Decoded decoded = DecodeWithLibpng(path);
  std::remove(path.c_str());
  EXPECT_EQ(decoded.width, 37);
  EXPECT_EQ(decoded.height, 11);
  EXPECT_EQ(decoded.rgb, image.pixels);
}

TEST(EncodePng, OnePixelImageIsValid) {
  absl::StatusOr<std::string> png = EncodePng(RgbImage(1, 1, 10, 20, 30));
  ASSERT_TRUE(png.ok()) << png.status();
  const std::string path = WriteTemp(*png, "png_writer_one");
  const Decoded decoded = DecodeWithLibpng(path);
  std::remove(path.c_str());
  EXPECT_EQ(decoded.width, 1);
  EXPECT_EQ(decoded.height, 1);
  EXPECT_EQ(decoded.rgb, (std::vector<uint8_t>{10, 20, 30}));
}

TEST(EncodePng, RefusesAnImageWithoutPixelsOrWithAShortBuffer) {
  EXPECT_EQ(EncodePng(RgbImage()).status().code(), absl::StatusCode::kInvalidArgument);
  RgbImage short_buffer(4, 4);
  short_buffer.pixels.resize(10);
  absl::StatusOr<std::string> png = EncodePng(short_buffer);
  EXPECT_EQ(png.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(png.status().message().find("48 bytes"), std::string::npos) << png.status();
}

}  // namespace
}  // namespace atlas::client
