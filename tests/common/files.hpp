#pragma once
// The file helpers every test module uses: committed fixtures (tests/reference, written by
// make_fixtures.py) and a scratch directory of the test's own.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace cacc::test {

/// tests/reference/<name>.
inline std::string fixture(const std::string& name) {
  return std::string(CACC_REFERENCE_DIR) + "/" + name;
}

/// The whole content of a file ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A fresh directory under the system's temporary directory, removed with everything in it when
/// the object goes. Named by process and a per-process count, so test modules running in
/// parallel (ctest -j) and nested TempDirs never share one.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    static std::atomic<unsigned> count{0};
    path = std::filesystem::temp_directory_path() /
           ("cacc-test-" + std::to_string(::getpid()) + "-" + std::to_string(count++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec; // a destructor must not throw
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& f) const { return (path / f).string(); }
  std::string str() const { return path.string(); }
  /// Writes `text` to `f` (relative to the directory), creating its parent directories.
  void write(const std::string& f, const std::string& text) const {
    std::filesystem::create_directories((path / f).parent_path());
    std::ofstream(path / f) << text;
  }
};

} // namespace cacc::test
