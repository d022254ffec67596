#include "atlas/client/drawing.h"

#include <gtest/gtest.h>

namespace atlas::client {
namespace {

const Rgb kBlack = {0, 0, 0};

size_t CountColor(const RgbImage& image, const Rgb& color) {
  size_t n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.At(x, y);
      n += p[0] == color[0] && p[1] == color[1] && p[2] == color[2];
    }
  }
  return n;
}

TEST(Drawing, RectanglesAndLinesAreClippedToTheImage) {
  RgbImage image(10, 10);
  FillRect(image, -5, -5, 8, 8, kBlack);
  EXPECT_EQ(CountColor(image, kBlack), 9u);
  RgbImage lines(10, 10);
  DrawLine(lines, 0, 0, 9, 9, 1, kBlack);  // the diagonal
  EXPECT_EQ(CountColor(lines, kBlack), 10u);
  DrawLine(lines, -20, 5, 30, 5, 1, kBlack);
  EXPECT_EQ(lines.At(0, 5)[0], 0);
  EXPECT_EQ(lines.At(9, 5)[0], 0);
}

TEST(Drawing, TextIsDrawnInTheFontAtItsScale) {
  EXPECT_EQ(TextWidth("ab", 1), 11);
  EXPECT_EQ(TextWidth("ab", 2), 22);
  EXPECT_EQ(TextHeight(3), 21);
  RgbImage image(20, 10);
  DrawText(image, 0, 0, "1", 1, kBlack);
  // "1": one pixel on five rows, two on the second, a three-pixel foot.
  EXPECT_EQ(CountColor(image, kBlack), 10u);
  EXPECT_EQ(image.At(2, 6)[0], 0);
  EXPECT_EQ(image.At(0, 0)[0], 255);
  RgbImage unknown(20, 10), question(20, 10);
  DrawText(unknown, 0, 0, "\x01", 1, kBlack);
  DrawText(question, 0, 0, "?", 1, kBlack);
  EXPECT_EQ(unknown.pixels, question.pixels);
}

}  // namespace
}  // namespace atlas::client
