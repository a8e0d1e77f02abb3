#pragma once
// Where the shipped default model is: $CACC_DEFAULT_MODEL, else the source tree's (a build), else
// the installed one. CACC_SOURCE_MODEL and CACC_INSTALLED_MODEL come from apps/CMakeLists.txt.
#include "cacc/core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace cacc::apps {

inline std::string default_model() {
  if (const char* e = std::getenv("CACC_DEFAULT_MODEL")) return e;
  for (const char* p : {CACC_SOURCE_MODEL, CACC_INSTALLED_MODEL})
    if (std::filesystem::is_regular_file(p)) return p;
  throw Error(std::string("the shipped default model is neither at ") + CACC_SOURCE_MODEL +
              " nor at " + CACC_INSTALLED_MODEL + ": pass --model M.h5");
}

} // namespace cacc::apps
