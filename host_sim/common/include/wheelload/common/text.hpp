#pragma once
/// How a tool quotes a piece of bad input in an error message: at most `max_bytes` of it, with
/// every byte that is not printable ASCII written as \xHH (tabs as \t, carriage returns as \r),
/// and "... (N bytes)" after a cut, so a 20 MB line or a binary file never floods the terminal.
#include <cstddef>
#include <string>
#include <string_view>

namespace wheelload::common {

inline std::string printable_excerpt(std::string_view text, std::size_t max_bytes = 200) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const std::size_t n = text.size() < max_bytes ? text.size() : max_bytes;
  out.reserve(n + 24);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    }
  }
  if (n < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace wheelload::common
