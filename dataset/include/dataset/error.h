#pragma once
#include <stdexcept>
#include <string>

namespace dataset {

// Input that does not follow the format: the message names file, line/field and value.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The file system failed us (cannot create, write, rename).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dataset
