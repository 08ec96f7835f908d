#include "dataset/error.h"

#include <fmt/format.h>

namespace dataset {

std::string OneLine(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c != 0x7f) {
      out += ch;
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (ch == '\t') {
      out += "\\t";
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  return out;
}

std::string Shown(std::string_view value, std::size_t max_chars) {
  if (value.size() <= max_chars) return OneLine(value);
  return OneLine(value.substr(0, max_chars)) + "...";
}

}  // namespace dataset
