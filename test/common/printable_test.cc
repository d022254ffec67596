#include "atlas/common/printable.h"

#include <gtest/gtest.h>

#include <string>

namespace atlas::common {
namespace {

TEST(PrintableTest, PlainTextAndUtf8AreUnchanged) {
  EXPECT_EQ(Printable("kitchen-2_v3.bt"), "kitchen-2_v3.bt");
  EXPECT_EQ(Printable("Küche \xe5\x8e\xa8\xe6\x88\xbf"), "Küche \xe5\x8e\xa8\xe6\x88\xbf");
  EXPECT_EQ(Printable(""), "");
}

TEST(PrintableTest, ControlCharactersAreWrittenAsHexEscapes) {
  EXPECT_EQ(Printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(Printable("\x1b[31mred"), "\\x1b[31mred");
  EXPECT_EQ(Printable("line\r\n"), "line\\x0d\\x0a");
  EXPECT_EQ(Printable("\x7f"), "\\x7f");
  EXPECT_TRUE(IsControlChar('\t'));
  EXPECT_FALSE(IsControlChar(' '));
  EXPECT_FALSE(IsControlChar('\x80'));  // UTF-8 continuation bytes are text
}

TEST(PrintableTest, DistinctTextsStayDistinct) {
  // A literal backslash-x sequence and the control character it spells print differently.
  EXPECT_EQ(Printable("\\x1b"), "\\\\x1b");
  EXPECT_NE(Printable("\\x1b"), Printable("\x1b"));
}

}  // namespace
}  // namespace atlas::common
