#pragma once
// Where the shipped default models are (docs/default-model.md): $CACC_DEFAULT_MODEL (the log
// model) or $CACC_DEFAULT_IMAGE_MODEL (the model for thesis images), else the source tree's (a
// build), else the installed one. CACC_SOURCE_MODEL_DIR and CACC_INSTALLED_MODEL_DIR come from
// apps/CMakeLists.txt.
#include "cacc/core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace cacc::apps {

namespace detail {
inline std::string shipped(const char* env, const std::string& file) {
  if (const char* e = std::getenv(env)) return e;
  const std::string source = std::string(CACC_SOURCE_MODEL_DIR) + "/" + file,
                    installed = std::string(CACC_INSTALLED_MODEL_DIR) + "/" + file;
  for (const auto& p : {source, installed})
    if (std::filesystem::is_regular_file(p)) return p;
  throw Error("the shipped model " + file + " is neither at " + source + " nor at " + installed +
              ": pass --model M.h5");
}
} // namespace detail

/// The default model for torque logs: models/default.h5.
inline std::string default_model() { return detail::shipped("CACC_DEFAULT_MODEL", "default.h5"); }

/// The default model for thesis images and thesis-format datasets: models/default-image.h5,
/// trained only on simulated logs (docs/default-model.md); also where cacc-train's default recipe
/// starts from on a thesis-format directory.
inline std::string default_image_model() {
  return detail::shipped("CACC_DEFAULT_IMAGE_MODEL", "default-image.h5");
}

} // namespace cacc::apps
