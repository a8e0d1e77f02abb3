#pragma once
/// \file
/// How cacc-tune compiles a candidate: the trial trainer's compile and link line as CMake wrote
/// it (build/share/cacc/tune/toolchain.txt, apps/CMakeLists.txt), the fingerprint of everything a
/// trial binary is built from besides its candidate header (a changed library compiles the
/// candidates again), and the precompiled header it may use (docs/tuning.md, "Candidates").
#include "cacc/core/error.hpp"
#include "cacc/core/fingerprint.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace cacc::tune {

/// A whole file as text; one that cannot be read throws, naming it.
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  if (!is) throw Error(p.string() + ": cannot read");
  return {std::istreambuf_iterator<char>(is), {}};
}

/// The first of a precompiled header's dependencies that is newer than it (or gone), if any.
/// `depfile` is the header build's dependency file (make syntax, `gch: dep dep \`); without one
/// every path of `fallback` counts as a dependency.
inline std::optional<std::filesystem::path>
newer_dependency(const std::filesystem::path& gch, const std::filesystem::path& depfile,
                 const std::vector<std::filesystem::path>& fallback) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto made = fs::last_write_time(gch, ec);
  if (ec) return std::nullopt; // no precompiled header: nothing to be stale
  std::vector<fs::path> deps = fallback;
  if (std::ifstream d(depfile); d) {
    deps.clear();
    for (std::string w; d >> w;)
      if (w != "\\" && w.back() != ':') deps.emplace_back(w);
  }
  for (const auto& p : deps) {
    const auto t = fs::last_write_time(p, ec);
    if (ec || t > made) return p;
  }
  return std::nullopt;
}

struct Toolchain {
  std::string text, compiler, version, launcher, source;
  std::vector<std::string> compile, link;
  std::string fingerprint; ///< of everything a trial binary is built from besides its header

  /// Reads a toolchain file; one that is not one throws, naming it.
  static Toolchain load(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    Toolchain t;
    t.text = read_text(path);
    std::istringstream is(t.text);
    std::string section;
    // An installed toolchain names its files relative to itself (the install prefix is chosen at
    // install time): @TOOLCHAIN_DIR@ is the directory the file is in.
    const std::string here = fs::absolute(path).parent_path().lexically_normal().string();
    for (std::string l; std::getline(is, l);) {
      for (auto at = l.find("@TOOLCHAIN_DIR@"); at != std::string::npos;
           at = l.find("@TOOLCHAIN_DIR@", at + here.size()))
        l.replace(at, 15, here);
      if (l.empty() || l[0] == '#') continue;
      if (l.front() == '[' && l.back() == ']') {
        section = l.substr(1, l.size() - 2);
        continue;
      }
      if (section == "compiler") t.compiler = l;
      if (section == "version") t.version = l;
      if (section == "launcher") t.launcher = l;
      if (section == "source") t.source = l;
      if (section == "compile") t.compile.push_back(l);
      if (section == "link") t.link.push_back(l);
    }
    if (t.compiler.empty() || t.source.empty() || t.link.empty())
      throw Error(path.string() + ": not a cacc-tune toolchain file (rebuild cacc)");
    // The binary depends on the trial source, the static library and every header under the
    // source tree's include/ and apps/common/: all of them go into the hash.
    Fnv1a f;
    f.add(t.text);
    f.add(read_text(t.source));
    for (const auto& l : t.link)
      if (l.size() > 2 && l.substr(l.size() - 2) == ".a" && fs::exists(l)) f.add(read_text(l));
    const fs::path src = fs::path(t.source).parent_path().parent_path();
    std::vector<fs::path> files;
    for (const auto* dir : {"include", "apps/common", "apps/tune"})
      if (fs::exists(src / dir))
        for (const auto& e : fs::recursive_directory_iterator(src / dir))
          if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& p : files) f.add(p.string()), f.add(read_text(p));
    t.fingerprint = f.hex();
    t.drop_stale_pch(files);
    return t;
  }

  /// GCC uses a precompiled header (`-include X` with X.gch beside it) without checking that the
  /// headers it was made from are unchanged: one older than any of them (as its build recorded
  /// them in X's trial_pch.d beside it; without that file, any of `sources`) is left out, with a
  /// warning, so that a candidate never mixes old declarations with a freshly built library.
  void drop_stale_pch(const std::vector<std::filesystem::path>& sources) {
    namespace fs = std::filesystem;
    for (std::size_t i = 0; i + 1 < compile.size(); ++i) {
      if (compile[i] != "-include") continue;
      const fs::path gch = compile[i + 1] + ".gch";
      const auto newer =
          newer_dependency(gch, fs::path(compile[i + 1]).replace_extension(".d"), sources);
      if (!newer) return;
      std::fprintf(stderr,
                   "cacc-tune: %s is older than %s: candidates compile without it (rebuild "
                   "cacc to precompile it again)\n",
                   gch.c_str(), newer->c_str());
      compile.erase(compile.begin() + std::ptrdiff_t(i), compile.begin() + std::ptrdiff_t(i) + 2);
      return;
    }
  }
};

} // namespace cacc::tune
