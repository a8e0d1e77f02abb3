#pragma once
/// \file
/// The one exception type cacc throws (at load and construction time, never in inference).
#include <stdexcept>
#include <string>

namespace cacc {

/// A clear, one-line description of what was wrong with a file, a shape or an argument.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace cacc
