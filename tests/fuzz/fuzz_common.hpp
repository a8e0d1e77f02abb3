#pragma once
// What every fuzz target shares: the input bytes as a file (the readers take paths, as the apps
// do), and the one rule a target checks: a reader either succeeds or throws cacc::Error (the
// one-line error the apps print). Anything else - another exception, a crash, a sanitizer
// report, a hang - is a finding; libFuzzer saves the input that caused it.
#include "cacc/core/error.hpp"
#include "h5_edit.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace cacc::fuzz {

/// A directory of this process's own in memory (/dev/shm) where there is one, else under the
/// system's temporary directory: every input is written there once.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    auto d = base / ("cacc-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes the input to `name` in the scratch directory and returns its path.
inline std::string as_file(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const auto p = scratch() / name;
  std::ofstream os(p, std::ios::binary | std::ios::trunc);
  os.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return p.string();
}

/// The file a target's reader gets: with CACC_FUZZ_RAW=1 in the environment the input bytes
/// themselves (raw mutations of the seed files), otherwise a copy of one of `templates` ('|'
/// separated) edited by the input's choices (h5_edit.hpp). Empty when there is nothing to read.
inline std::string hdf5_input(const std::uint8_t* data, std::size_t size, const std::string& name,
                              const std::string& templates);

/// Runs f; cacc::Error is the expected way to refuse an input, everything else propagates (and
/// libFuzzer reports the uncaught exception as a crash).
template <class F>
int refuse_or_read(F&& f) {
  try {
    f();
  } catch (const cacc::Error&) {
  }
  return 0;
}

inline std::string hdf5_input(const std::uint8_t* data, std::size_t size, const std::string& name,
                              const std::string& templates) {
  static const bool raw = [] {
    const char* e = std::getenv("CACC_FUZZ_RAW");
    return e && std::string(e) == "1";
  }();
  if (raw) return as_file(data, size, name);
  std::vector<std::string> t;
  for (std::size_t at = 0; at <= templates.size();) {
    const std::size_t end = std::min(templates.find('|', at), templates.size());
    t.push_back(templates.substr(at, end - at));
    at = end + 1;
  }
  FuzzedDataProvider in(data, size);
  const std::string& from = t[in.ConsumeIntegralInRange<std::size_t>(0, t.size() - 1)];
  const std::string path = (scratch() / name).string();
  return edit_copy(from, path, in) ? path : std::string();
}

} // namespace cacc::fuzz
