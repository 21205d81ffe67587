#include "cleggtune/common/excerpt.h"

#include <cstdio>

namespace cleggtune {

namespace {

std::string Escape(std::string_view text, std::size_t max_bytes, bool quotes) {
  std::string out;
  const std::size_t n = text.size() < max_bytes ? text.size() : max_bytes;
  out.reserve(n + 8);
  const auto hex = [&out](unsigned char c) {
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", c);
    out += code;
  };
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      // Valid UTF-8 is kept (names in other scripts stay readable), except
      // the C1 controls U+0080..U+009F; any other byte is escaped.
      const std::size_t len = c >= 0xf0 && c < 0xf5 ? 4 : c >= 0xe0 && c < 0xf0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
      bool valid = len > 0 && i + len <= n;
      for (std::size_t k = 1; valid && k < len; ++k)
        valid = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
      const bool c1 = len == 2 && c == 0xc2 && static_cast<unsigned char>(text[i + 1]) < 0xa0;
      if (valid && !c1) {
        out.append(text.substr(i, len));
        i += len;
      } else {
        hex(c);
        ++i;
      }
      continue;
    }
    switch (c) {
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\\': out += quotes ? "\\\\" : "\\"; break;
      case '\'': out += quotes ? "\\'" : "'"; break;
      default:
        if (c < 0x20 || c == 0x7f) hex(c);
        else out += static_cast<char>(c);
    }
    ++i;
  }
  if (text.size() > n) out += "...";
  return out;
}

}  // namespace

std::string EscapeForMessage(std::string_view text, std::size_t max_bytes) { return Escape(text, max_bytes, true); }

std::string EscapeControlCharacters(std::string_view text) { return Escape(text, text.size(), false); }

std::string QuoteExcerpt(std::string_view text, std::size_t max_bytes) {
  // Appended piece by piece ("'" + string trips GCC 12's -Wrestrict at -O3).
  std::string out(1, '\'');
  out.append(EscapeForMessage(text, max_bytes));
  out.push_back('\'');
  if (text.size() > max_bytes) out += " (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace cleggtune
