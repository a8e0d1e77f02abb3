#pragma once
// The message of the cacc::Error that f throws ("" when it throws none).
#include "cacc/core/error.hpp"

#include <functional>
#include <string>

namespace cacc::test {

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

} // namespace cacc::test
