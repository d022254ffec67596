// Text that is safe to print on a terminal or into a DOT label: ids and messages come from
// clients and may hold control characters (an ESC starts a terminal escape sequence, a CR
// overwrites the line, a NUL ends a C string early).
//
// Thread safety: free functions; safe to call concurrently.
#pragma once

#include <string>
#include <string_view>

namespace atlas::common {

// True when `c` is a control character: a byte below 0x20, or DEL (0x7f).
constexpr bool IsControlChar(char c) {
  const unsigned char byte = static_cast<unsigned char>(c);
  return byte < 0x20 || byte == 0x7f;
}

// `text` with each control character written as \xHH (two lower-case hex digits) and each
// backslash doubled, so that distinct texts stay distinct; every other byte is kept (UTF-8
// passes through). Text without control characters or backslashes comes back unchanged.
std::string Printable(std::string_view text);

}  // namespace atlas::common
