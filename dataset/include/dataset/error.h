#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace dataset {

// `text` on one line: control characters (line breaks, tabs, NUL...) as C escapes (\n, \r, \t,
// \xNN), and so are bytes that are not UTF-8, so that an error message quoting a file's bytes stays
// one line of valid text.
std::string OneLine(std::string_view text);

// True if `text` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool ValidUtf8(std::string_view text);

// `value` for a message: at most `max_chars` bytes (then "..."), on one line.
std::string Shown(std::string_view value, std::size_t max_chars = 40);

// Input that does not follow the format: the message names file, line/field and value, on one line.
class FormatError : public std::runtime_error {
 public:
  explicit FormatError(const std::string& what) : std::runtime_error(OneLine(what)) {}
  explicit FormatError(const char* what) : FormatError(std::string(what)) {}
};

// The file system failed us (cannot create, write, rename).
class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& what) : std::runtime_error(OneLine(what)) {}
  explicit IoError(const char* what) : IoError(std::string(what)) {}
};

}  // namespace dataset
