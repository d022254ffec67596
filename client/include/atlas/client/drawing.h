// Pixel drawing on an RgbImage for atlasctl's pictures: filled rectangles, lines and text in a
// small built-in 5 x 7 pixel font (digits, letters of both cases and the punctuation ids and
// numbers use; any other character is drawn as '?'). Everything is clipped to the image.
//
// Thread safety: free functions; an image must not be drawn on by two threads at once.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "atlas/client/png_writer.h"

namespace atlas::client {

using Rgb = std::array<uint8_t, 3>;

void FillRect(RgbImage& image, int x, int y, int width, int height, const Rgb& color);

// A straight line from (x0, y0) to (x1, y1), `thickness` pixels wide (square pen).
void DrawLine(RgbImage& image, int x0, int y0, int x1, int y1, int thickness, const Rgb& color);

// Each font pixel is a `scale` x `scale` block; characters advance by 6 * scale pixels.
constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;
int TextWidth(std::string_view text, int scale);
int TextHeight(int scale);
// (x, y) is the top-left corner of the first character.
void DrawText(RgbImage& image, int x, int y, std::string_view text, int scale, const Rgb& color);

}  // namespace atlas::client
