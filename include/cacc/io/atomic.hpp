#pragma once
/// \file
/// Outputs appear whole or not at all: write to a temporary beside the target (created
/// exclusively, never through a link), then rename. Nothing a run did not write is deleted.
#include "cacc/core/error.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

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

/// The file a directory written by write_directory_atomically holds: only a directory with it
/// is replaced by a later run (a user's own directory at the output path is never deleted).
inline constexpr const char* output_marker = ".cacc-output";

/// Refuses, before any work, an output that is one of the inputs (`cacc-calibrate --logs v.h5
/// --out v.h5` overwrote its input), naming the flag and the file.
inline void check_not_input(const std::string& output, const std::string& flag,
                            const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& in : inputs)
    if (fs::equivalent(output, in, ec))
      throw Error(flag + " " + output + ": is an input of this run (" + in +
                  "); write the output elsewhere");
}

namespace detail {

/// `path` without trailing separators ("ds/" is the directory ds: its temporary goes beside it,
/// not inside a directory that does not exist yet).
inline std::string without_trailing_slash(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

/// `<path>.tmp-<pid>-<random>`: unpredictable, so that nobody plants a link there beforehand
/// (and it is created exclusively anyway).
inline std::string temporary_name(const std::string& path) {
  std::random_device rd;
  char suffix[24];
  std::snprintf(suffix, sizeof suffix, "%08x%08x", rd(), rd());
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + suffix;
}

/// Removes `<path>.tmp-<pid>[-<random>]` files and directories whose process is gone (a run
/// killed midway): only a live process's temporary is left alone.
inline void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p(path);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  const std::string prefix = p.filename().string() + ".tmp-";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string pid = name.substr(prefix.size());
    if (const auto dash = pid.find('-'); dash != std::string::npos) pid.resize(dash);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const long n = std::strtol(pid.c_str(), nullptr, 10);
    if (n > 0 && ::kill(pid_t(n), 0) != 0 && errno == ESRCH) fs::remove_all(it->path(), ec);
  }
}

/// Refuses a directory output that would replace what cacc did not write, or a directory the
/// run stands in (`--out . --force` emptied the working directory).
inline void check_replaceable_directory(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) return;
  if (fs::is_symlink(fs::symlink_status(path, ec)) || !fs::is_directory(path, ec))
    throw Error(path + ": exists and is not a directory cacc wrote; it is left as it is "
                       "(choose another output, or remove it yourself)");
  const fs::path here = fs::weakly_canonical(fs::current_path(ec), ec);
  const fs::path target = fs::weakly_canonical(path, ec);
  for (fs::path p = here; !p.empty(); p = p.parent_path()) {
    if (p == target)
      throw Error(path + ": is the working directory or holds it; it is never replaced");
    if (p == p.parent_path()) break;
  }
  if (!fs::is_regular_file(fs::path(path) / output_marker, ec))
    throw Error(path + ": a directory cacc did not write (no " + output_marker +
                " in it); it is left as it is (choose another output, or remove it yourself)");
}

enum class Kind { file, directory };

template <class F>
void write_staged(std::string path, F&& write, Kind kind) {
  namespace fs = std::filesystem;
  path = without_trailing_slash(path);
  std::error_code ec;
  // Before any work: what the output would replace.
  if (kind == Kind::file && fs::is_directory(path, ec))
    throw Error(path + ": is a directory, not a file (it is left as it is)");
  if (kind == Kind::directory) check_replaceable_directory(path);
  remove_stale_temporaries(path);
  const std::string tmp = temporary_name(path);
  // Created exclusively, never through a link someone left there.
  if (kind == Kind::file) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0)
      throw Error(path + ": cannot create file (" +
                  std::error_code(errno, std::generic_category()).message() + ")");
    ::close(fd);
  } else {
    if (::mkdir(tmp.c_str(), 0777) != 0)
      throw Error(path + ": cannot write there (" +
                  std::error_code(errno, std::generic_category()).message() + ")");
    std::ofstream(fs::path(tmp) / output_marker) << "written by cacc; a later run may replace it\n";
  }
  const int errno_before = errno;
  errno = 0;
  try {
    write(tmp);
  } catch (const Error& e) {
    const int err = errno;
    fs::remove_all(tmp, ec);
    std::string m = e.what();
    for (std::size_t at = m.find(tmp); at != std::string::npos; at = m.find(tmp, at))
      m.replace(at, tmp.size(), path);
    const std::string full = std::error_code(err, std::generic_category()).message();
    if ((err == ENOSPC || err == EDQUOT || err == EFBIG) && m.find(full) == std::string::npos)
      m += " (" + full + ")";
    throw Error(m);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  errno = errno_before;
  // A directory replaces the old one in one step (the two swap places), so that no signal can
  // leave it half deleted; only then is the old one, now at the temporary's name, removed.
  if (kind == Kind::directory && fs::is_directory(path, ec)) {
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) != 0) {
      const std::string why = std::error_code(errno, std::generic_category()).message();
      fs::remove_all(tmp, ec);
      throw Error(path + ": cannot replace it (" + why + ")");
    }
    fs::remove_all(tmp, ec);
    return;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove_all(tmp, ec);
    throw Error(path + ": cannot write (" + why + ")");
  }
}

} // namespace detail

/// Refuses, before the work, an output path that write_atomically (`directory` false) or
/// write_directory_atomically (true) would refuse after it: a directory where a file goes, a
/// directory cacc did not write, the working directory. Throws one line naming the path.
inline void check_output(const std::string& path, bool directory) {
  const std::string p = detail::without_trailing_slash(path);
  if (!directory) return check_writable(p);
  detail::check_replaceable_directory(p);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = fs::path(p).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0)
    throw Error(p + ": cannot write there (" + dir.string() + " is no writable directory)");
}

/// Calls write(tmp_path) with a new empty file at tmp_path, then renames it to path: the output
/// appears whole or not at all. An existing directory at path is refused before the work (never
/// deleted). If write throws, the temporary is removed and the target is left as it was; the
/// error names `path`, not the temporary, and says when the disk was full. Temporaries of runs
/// that were killed are removed first.
template <class F>
void write_atomically(const std::string& path, F&& write) {
  detail::write_staged(path, std::forward<F>(write), detail::Kind::file);
}

/// The same for a directory: write(tmp_path) fills a new directory; an existing one at path is
/// replaced whole, and only if cacc wrote it (it holds io::output_marker) and the run does not
/// stand in it. Refused before the work otherwise.
template <class F>
void write_directory_atomically(const std::string& path, F&& write) {
  detail::write_staged(path, std::forward<F>(write), detail::Kind::directory);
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
