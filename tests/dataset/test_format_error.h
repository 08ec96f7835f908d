#pragma once
// The message of the dataset::FormatError a callable throws; a test failure if it throws nothing or
// something else.

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "dataset/error.h"

namespace rfutest {

inline std::string FormatErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const dataset::FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected dataset::FormatError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected dataset::FormatError, nothing was thrown";
  return {};
}

}  // namespace rfutest
