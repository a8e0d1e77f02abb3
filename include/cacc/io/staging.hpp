#pragma once
/// \file
/// The outputs of one run in one directory, written into a hidden folder inside it and moved
/// into place only when the run succeeds: a run that fails leaves no partial files behind. A run
/// killed midway (SIGTERM, SIGKILL) cannot clean up after itself; its folder,
/// `OUT/.cacc-staging.tmp-PID-RANDOM`, is removed by the next run into OUT once that process is
/// gone (io::detail::remove_stale_temporaries, as for single files).
#include "cacc/core/error.hpp"
#include "cacc/io/atomic.hpp"

#include <filesystem>
#include <iterator>
#include <set>
#include <string>
#include <vector>

namespace cacc::io {

class Staging {
public:
  explicit Staging(std::string out_dir) : out_(detail::without_trailing_slash(std::move(out_dir))) {
    namespace fs = std::filesystem;
    std::error_code ec;
    created_ = !fs::exists(out_, ec);
    fs::create_directories(out_, ec);
    if (ec || !fs::is_directory(out_)) throw Error(out_ + ": cannot create the output directory");
    detail::remove_stale_temporaries(out_ + "/.cacc-staging");
    tmp_ = detail::temporary_name(out_ + "/.cacc-staging");
    if (!fs::create_directory(tmp_, ec) || ec)
      throw Error(out_ + ": cannot write there (" +
                  (ec ? ec.message() : std::string("a folder of that name exists")) + ")");
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  ~Staging() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove_all(tmp_, ec);
    if (created_) std::filesystem::remove(out_, ec); // only if still empty
  }

  /// Where to write `rel` (a path relative to the output directory) for now.
  std::string path(const std::string& rel) {
    const std::filesystem::path p = std::filesystem::path(tmp_) / rel;
    std::filesystem::create_directories(p.parent_path());
    files_.push_back(rel);
    return p.string();
  }
  /// The final place of `rel`.
  std::string final_path(const std::string& rel) const { return out_ + "/" + rel; }
  /// The hidden folder the files are written into until commit().
  const std::string& folder() const noexcept { return tmp_; }

  /// Moves every staged file to its final place, replacing what was there; a staged folder
  /// (`images/` of cacc-predict) replaces the old one whole, so that it holds this run's files
  /// only (an earlier run's images stayed beside the new ones).
  /// Every target is checked before the first is moved: a file whose place is a directory (or
  /// a folder whose place is a file) fails the commit with nothing moved.
  void commit() {
    namespace fs = std::filesystem;
    std::set<std::string> folders, files;
    for (const auto& rel : files_) {
      const fs::path r(rel);
      (std::distance(r.begin(), r.end()) > 1 ? folders : files).insert(r.begin()->string());
    }
    std::error_code ec;
    for (const auto& f : files)
      if (fs::is_directory(fs::symlink_status(fs::path(out_) / f, ec)))
        throw Error(final_path(f) + ": is a directory, not a file; nothing was written");
    for (const auto& f : folders)
      if (const auto st = fs::symlink_status(fs::path(out_) / f, ec);
          fs::exists(st) && !fs::is_directory(st))
        throw Error(final_path(f) + ": is not a directory; nothing was written");
    for (const auto& f : files) fs::rename(fs::path(tmp_) / f, fs::path(out_) / f);
    for (const auto& f : folders) {
      fs::remove_all(fs::path(out_) / f);
      fs::rename(fs::path(tmp_) / f, fs::path(out_) / f);
    }
    fs::remove_all(tmp_);
    committed_ = true;
  }

private:
  std::string out_, tmp_;
  std::vector<std::string> files_;
  bool created_ = false, committed_ = false;
};

} // namespace cacc::io
