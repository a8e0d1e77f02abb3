#pragma once
/// \file
/// Outputs appear whole or not at all: write to a temporary file beside the target, then rename.
#include "cacc/core/error.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace cacc::io {

/// Calls write(tmp_path), then renames tmp_path to path. If write throws, the temporary is removed
/// and the target is left as it was.
template <class F>
void write_atomically(const std::string& path, F&& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(path + ": cannot write (" + ec.message() + ")");
  }
}

/// A text file written atomically; `fill(std::ostream&)` produces its contents.
template <class F>
void write_text_atomically(const std::string& path, F&& fill) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw Error(path + ": cannot create file");
    fill(os);
    os.flush();
    if (!os) throw Error(path + ": write failed");
  });
}

} // namespace cacc::io
