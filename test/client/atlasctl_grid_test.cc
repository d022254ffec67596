// atlasctl grid and render against a real atlasd holding building 079 (geb079.bt, 8 cm): the
// PGM and YAML read back as map_server reads them, the PNG decodes (libpng) to the PGM's greys,
// and bad options are refused with the usage exit code before anything is written.
#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "atlasctl_fixture.h"

namespace atlas::client {
namespace {

using testing::Lines;
using testing::ProcessResult;
using testing::ReadWholeFile;

const std::string kDataDir = ATLAS_TEST_DATA_DIR;

struct Pgm {
  int width = 0;
  int height = 0;
  std::string pixels;
};

// A binary PGM as map_server reads it: magic, comments, size, maximum value, then the bytes.
Pgm ParsePgm(const std::string& bytes) {
  std::istringstream in(bytes);
  std::string magic;
  in >> magic;
  EXPECT_EQ(magic, "P5");
  in >> std::ws;
  while (in.peek() == '#') {
    std::string comment;
    std::getline(in, comment);
  }
  Pgm pgm;
  int max_value = 0;
  in >> pgm.width >> pgm.height >> max_value;
  EXPECT_EQ(max_value, 255);
  in.get();  // the one whitespace byte before the pixels
  pgm.pixels.assign(std::istreambuf_iterator<char>(in), {});
  return pgm;
}

// "key: value" lines of the map_server YAML.
std::map<std::string, std::string> ParseYaml(const std::string& text) {
  std::map<std::string, std::string> keys;
  for (const std::string& line : Lines(text)) {
    const size_t colon = line.find(": ");
    if (colon != std::string::npos) keys[line.substr(0, colon)] = line.substr(colon + 2);
  }
  return keys;
}

std::vector<uint8_t> DecodePngGrey(const std::string& path, int* width, int* height) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, path.c_str()) == 0) return {};
  png.format = PNG_FORMAT_GRAY;
  std::vector<uint8_t> grey(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, grey.data(), 0, nullptr) == 0) return {};
  *width = static_cast<int>(png.width);
  *height = static_cast<int>(png.height);
  return grey;
}

class AtlasctlGrid : public AtlasctlTest {
 protected:
  static void SetUpTestSuite() {
    AtlasctlTest::SetUpTestSuite();
    if (port_.empty()) return;
    Ctl({"upload", "--robot", "r1", "--id", "geb079", kDataDir + "/geb079.bt"});
    Ctl({"jobs", "--wait", "--timeout", "600"}, 700);
  }
};

TEST_F(AtlasctlGrid, WritesMapServerPgmYamlAndPng) {
  const std::string out = dir_ + "/room.pgm";
  const ProcessResult r = Ctl({"grid", "--min", "-4.01,-2.97,0.1", "--max", "4.01,3.01,1.8",
                               "--band", "0.2,1.5", "-o", out, "--png"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("100 x 75 cells at 0.08 m"), std::string::npos) << r.out;

  const Pgm pgm = ParsePgm(ReadWholeFile(out));
  ASSERT_EQ(pgm.width, 100);
  ASSERT_EQ(pgm.height, 75);
  ASSERT_EQ(pgm.pixels.size(), 100u * 75u);
  std::map<int, size_t> values;
  for (char c : pgm.pixels) ++values[static_cast<uint8_t>(c)];
  EXPECT_EQ(values.size(), 3u);  // occupied 0, free 254, unknown 205 and nothing else
  EXPECT_GT(values[0], 150u);
  EXPECT_GT(values[254], 750u);
  // The counts atlasctl printed are the image's.
  EXPECT_NE(r.out.find("occupied " + std::to_string(values[0]) + ", free " +
                       std::to_string(values[254]) + ", unknown " + std::to_string(values[205])),
            std::string::npos)
      << r.out;

  std::map<std::string, std::string> yaml = ParseYaml(ReadWholeFile(dir_ + "/room.yaml"));
  EXPECT_EQ(yaml["image"], "room.pgm");
  EXPECT_NEAR(std::stod(yaml["resolution"]), 0.08, 1e-9);
  EXPECT_EQ(yaml["origin"], "[-4.000000, -2.960000, 0.000000]");
  EXPECT_EQ(yaml["negate"], "0");
  EXPECT_EQ(yaml["occupied_thresh"], "0.65");
  EXPECT_EQ(yaml["free_thresh"], "0.196");

  int width = 0, height = 0;
  const std::vector<uint8_t> grey = DecodePngGrey(dir_ + "/room.png", &width, &height);
  ASSERT_EQ(width, 100);
  ASSERT_EQ(height, 75);
  EXPECT_EQ(std::string(grey.begin(), grey.end()), pgm.pixels);
}

TEST_F(AtlasctlGrid, RenderWritesALargePictureWithALegend) {
  const std::string out = dir_ + "/render.png";
  const ProcessResult r = Ctl(
      {"render", "--min", "-4.01,-2.97,0.1", "--max", "4.01,3.01,1.8", "--by-robot", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 submaps of 1 robots"), std::string::npos) << r.out;
  int width = 0, height = 0;
  ASSERT_FALSE(DecodePngGrey(out, &width, &height).empty());
  // 100 x 75 cells as 12-pixel blocks, margins and the legend beside them.
  EXPECT_EQ(width, 16 + 1200 + 32 + 320);
  EXPECT_EQ(height, 16 + 900 + 16);
}

TEST_F(AtlasctlGrid, BadOptionsAreUsageErrorsAndWriteNothing) {
  const std::string out = dir_ + "/bad.pgm";
  ExpectOneErrorLine(Ctl({"grid", "--min", "0,0,0", "--max", "1,1,1", "-o", dir_ + "/x.png"}), 2,
                     "atlasctl: grid: -o must name a .pgm file");
  ExpectOneErrorLine(Ctl({"grid", "--min", "1,0,0", "--max", "0,1,1", "-o", out}), 2,
                     "atlasctl: grid: --min must not exceed --max");
  ExpectOneErrorLine(Ctl({"grid", "--min", "0,0,0", "--max", "1,1,1", "--band", "1,0", "-o", out}),
                     2, "atlasctl: grid: --band: ZMIN 1 must not exceed ZMAX 0");
  ExpectOneErrorLine(
      Ctl({"grid", "--min", "0,0,0", "--max", "1,1,1", "--band", "nan,1", "-o", out}), 2,
      "atlasctl: grid: --band: expected ZMIN,ZMAX");
  // The server's refusal: a band outside the box.
  ExpectOneErrorLine(Ctl({"grid", "--min", "0,0,0", "--max", "1,1,1", "--band", "0,2", "-o", out}),
                     1, "atlasctl: grid: INVALID_ARGUMENT: height band");
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/bad.yaml"));
}

}  // namespace
}  // namespace atlas::client
