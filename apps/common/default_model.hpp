#pragma once
// Where the shipped default models are (docs/default-model.md): $CACC_DEFAULT_MODEL (the log
// model) or $CACC_DEFAULT_IMAGE_MODEL (the model for thesis images); else, for a program of the
// build tree, the source tree's; for an installed one, the prefix's it runs from (share/cacc
// beside its bin/, whatever prefix it was installed to), then the configured one, never the build
// tree's. CACC_SOURCE_MODEL_DIR, CACC_BUILD_BIN_DIR, CACC_RELATIVE_MODEL_DIR and
// CACC_INSTALLED_MODEL_DIR come from apps/CMakeLists.txt.
#include "cacc/core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace cacc::apps {

namespace detail {
inline std::string shipped(const char* env, const std::string& file) {
  namespace fs = std::filesystem;
  if (const char* e = std::getenv(env)) return e;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path here = ec ? fs::path() : exe.parent_path();
  const bool in_build = !here.empty() && fs::equivalent(here, CACC_BUILD_BIN_DIR, ec);
  std::vector<std::string> where;
  if (in_build)
    where.push_back(std::string(CACC_SOURCE_MODEL_DIR) + "/" + file);
  else {
    if (!here.empty())
      where.push_back((here / CACC_RELATIVE_MODEL_DIR / file).lexically_normal().string());
    where.push_back(std::string(CACC_INSTALLED_MODEL_DIR) + "/" + file);
  }
  for (const auto& p : where)
    if (fs::is_regular_file(p)) return p;
  std::string tried;
  for (const auto& p : where) tried += (tried.empty() ? "" : " nor at ") + p;
  throw Error("the shipped model " + file + " is neither at " + tried + ": pass --model M.h5");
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
