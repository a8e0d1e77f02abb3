#pragma once
/// \file
/// Outputs appear whole or not at all: write to a temporary file beside the target, then rename.
#include "cacc/core/error.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace cacc::io {

/// Checks, before any work, that an output file can be written at `path`: its directory exists
/// and is writable, and `path` is no directory. Throws one line naming the path.
inline void check_writable(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw Error("an output path is empty");
  if (fs::is_directory(path, ec)) throw Error(path + ": is a directory, not a file");
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    throw Error(path + ": cannot write there (no directory " + dir.string() + ")");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(path + ": cannot write there (" + dir.string() + " is not writable)");
}

namespace detail {
/// Removes `<path>.tmp-<pid>` files and directories whose process is gone (a run killed midway):
/// only a live process's temporary is left alone.
inline void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string prefix = p.filename().string() + ".tmp-";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const long n = std::strtol(pid.c_str(), nullptr, 10);
    if (n > 0 && ::kill(pid_t(n), 0) != 0 && errno == ESRCH) fs::remove_all(it->path(), ec);
  }
}
} // namespace detail

/// Calls write(tmp_path), then renames tmp_path to path: a file, or a directory that replaces
/// the old one whole. If write throws, the temporary is removed and the target is left as it
/// was; the error names `path`, not the temporary, and says when the disk was full. Temporaries
/// of runs that were killed are removed first.
template <class F>
void write_atomically(const std::string& path, F&& write) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  detail::remove_stale_temporaries(path);
  const int errno_before = errno;
  errno = 0;
  try {
    write(tmp);
  } catch (const Error& e) {
    const int err = errno;
    std::error_code ec;
    fs::remove_all(tmp, ec);
    std::string m = e.what();
    for (std::size_t at = m.find(tmp); at != std::string::npos; at = m.find(tmp, at))
      m.replace(at, tmp.size(), path);
    const std::string full = std::error_code(err, std::generic_category()).message();
    if ((err == ENOSPC || err == EDQUOT || err == EFBIG) && m.find(full) == std::string::npos)
      m += " (" + full + ")";
    throw Error(m);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  errno = errno_before;
  std::error_code ec;
  if (fs::exists(path, ec) && (fs::is_directory(tmp, ec) || fs::is_directory(path, ec)))
    fs::remove_all(path, ec); // rename replaces a file, not a directory
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove_all(tmp, ec);
    throw Error(path + ": cannot write (" + why + ")");
  }
}

/// A text file written atomically; `fill(std::ostream&)` produces its contents.
template <class F>
void write_text_atomically(const std::string& path, F&& fill) {
  write_atomically(path, [&](const std::string& tmp) {
    // errno is read where the failure happens ("cannot write (Success)" read it too late).
    auto why = [] {
      const int err = errno;
      return err ? " (" + std::error_code(err, std::generic_category()).message() + ")"
                 : std::string();
    };
    errno = 0;
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw Error(path + ": cannot create file" + why());
    fill(os);
    os.flush();
    if (!os) throw Error(path + ": write failed" + why());
  });
}

} // namespace cacc::io
