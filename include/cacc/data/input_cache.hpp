#pragma once
/// \file
/// Decoded network inputs of a thesis-format dataset, kept on disk so that a dataset's PNGs are
/// decoded and preprocessed once, not in every run and tuning trial (the thesis's 3 402 images:
/// 12.4 s to decode, about 0.2 s to read back, measured on the 2-core development machine).
///
/// An entry is one HDF5 file, `<dir>/<fingerprint>.h5`: attributes `format`
/// ("cacc-input-cache"), `version` (2) and `x_checksum` (the FNV-1a of /x's bytes), /key uint8
/// [L] (the text below) and /x float32 [N, per-sample]. The key is cacc's version, the recipe (what
/// the images became: the preprocessing or the profile) and, per sample in order, its file's path
/// (its directory made canonical), size and modification time, so an edited, added, removed or
/// reordered image, or another preprocessing, is another entry; the whole key is compared on
/// reading, not only its fingerprint. Entries are written staged and renamed
/// (io::write_atomically), so two processes filling the same entry (a parallel search) cannot leave
/// half a file; the least recently used beyond `keep` are removed.
///
/// An entry is not trusted blindly: its /x must match its checksum (an entry edited after it was
/// written), and a few of its rows (the first, the middle, the last and two picked by the key)
/// must equal a fresh decode of their images (an entry whose rows were reordered or replaced,
/// checksum and all): a few milliseconds against the seconds the cache saves.
///
/// The cache only saves time: an entry that cannot be read (corrupt, truncated, another
/// version, failing those checks) or written (a read-only or full disk) is a one-line warning on
/// stderr and the images are decoded as without a cache.
#include "cacc/core/error.hpp"
#include "cacc/core/fingerprint.hpp"
#include "cacc/core/version.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <system_error>
#include <vector>

namespace cacc::data {

/// `$CACC_CACHE_DIR`, else `$XDG_CACHE_HOME/cacc`, else `$HOME/.cache/cacc`, else none ("").
inline std::string default_cache_dir() {
  auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : std::string();
  };
  if (auto d = env("CACC_CACHE_DIR"); !d.empty()) return d;
  if (auto d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/cacc";
  if (auto d = env("HOME"); !d.empty()) return d + "/.cache/cacc";
  return {};
}

struct InputCache {
  std::string dir;      ///< where entries live; empty: no cache (decode every time)
  std::size_t keep = 8; ///< entries kept, the most recently used
  bool verbose = true;  ///< say on stdout where the inputs came from

  /// The cache programs use: default_cache_dir(), or none when `enabled` is false (--no-cache).
  static InputCache standard(bool enabled) {
    return InputCache{enabled ? default_cache_dir() : ""};
  }
};

inline constexpr const char* input_cache_format = "cacc-input-cache";
inline constexpr std::int64_t input_cache_version = 2;

/// The checksum an entry records of its inputs: FNV-1a of their bytes, hex.
inline std::string input_cache_checksum(const std::vector<float>& x) {
  Fnv1a f;
  f.add_bytes(x.data(), x.size() * sizeof(float));
  return f.hex();
}

/// The text that identifies the inputs `recipe` makes of `ds`'s images (see the file comment).
/// An image that cannot be stat'ed is an error naming it.
inline std::string input_cache_key(const Dataset& ds, const std::string& recipe) {
  namespace fs = std::filesystem;
  std::string key = std::string(input_cache_format) + " " + std::to_string(input_cache_version) +
                    " cacc " + version + "\nrecipe " + recipe + "\n";
  key.reserve(key.size() + ds.samples.size() * 96);
  // Directories resolved once each (a thesis set has one per class), files by one stat each.
  std::map<std::string, std::string> dirs;
  for (const auto& s : ds.samples) {
    const fs::path p(s.path);
    auto [it, fresh] = dirs.try_emplace(p.parent_path().string());
    std::error_code ec;
    if (fresh) it->second = fs::canonical(it->first.empty() ? "." : it->first, ec).string();
    struct stat st {};
    if (ec || ::stat(s.path.c_str(), &st) != 0)
      throw Error(s.path + ": cannot read its size and time (" +
                  (ec ? ec.message() : std::string(std::strerror(errno))) + ")");
    key += it->second + "/" + p.filename().string() + " " + std::to_string(st.st_size) + " " +
           std::to_string(std::int64_t(st.st_mtim.tv_sec)) + "." +
           std::to_string(st.st_mtim.tv_nsec) + "\n";
  }
  return key;
}

namespace detail {
inline void cache_warning(const std::string& what) {
  std::fprintf(stderr, "warning: input cache: %s; decoding the images instead\n", what.c_str());
}

/// The entry's inputs if it holds exactly `key` and n x per finite values; throws otherwise.
inline std::vector<float> read_cache_entry(const std::string& path, const std::string& key,
                                           std::size_t n, std::size_t per) {
  h5::File f = h5::File::open(path);
  const hid_t r = f.id();
  if (!h5::has_attr(r, "format") || h5::read_string_attr(r, "format", path) != input_cache_format)
    throw Error(path + ": not a cacc input cache entry");
  if (const auto v = h5::read_numeric_attrs<std::int64_t>(r, "version", path);
      v.size() != 1 || v[0] != input_cache_version)
    throw Error(path + ": input cache version " + std::to_string(v.empty() ? 0 : v[0]) +
                ", this cacc reads version " + std::to_string(input_cache_version));
  const auto k = h5::read_array<std::uint8_t>(r, "key", path);
  if (k.data.size() != key.size() || !std::equal(key.begin(), key.end(), k.data.begin()))
    throw Error(path + ": holds other images or another preprocessing (fingerprint collision)");
  auto x = h5::read_array<float>(r, "x", path);
  if (x.dims.size() != 2 || x.dims[0] != n || x.dims[1] != per)
    throw Error(path + ": /x is " + h5::dims_str(x.dims) + ", expected [" + std::to_string(n) +
                ", " + std::to_string(per) + "]");
  for (float v : x.data)
    if (!std::isfinite(v)) throw Error(path + ": /x contains a non-finite value");
  if (!h5::has_attr(r, "x_checksum") ||
      h5::read_string_attr(r, "x_checksum", path) != input_cache_checksum(x.data))
    throw Error(path + ": /x does not match its checksum (changed after it was written)");
  return std::move(x.data);
}

/// The rows an entry's spot check decodes afresh: the first, the middle, the last and two more
/// picked by the key's fingerprint (the same every run, different per entry).
inline std::vector<std::size_t> spot_check_rows(std::size_t n, std::uint64_t fingerprint) {
  std::vector<std::size_t> rows;
  if (n == 0) return rows;
  for (std::size_t i : {std::size_t(0), n / 2, n - 1, std::size_t(fingerprint % n),
                        std::size_t((fingerprint >> 32) % n)})
    if (std::find(rows.begin(), rows.end(), i) == rows.end()) rows.push_back(i);
  return rows;
}

/// Removes all but the `keep` most recently used entries of `dir`.
inline void trim_cache(const std::string& dir, std::size_t keep) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, fs::path>> entries;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".h5" && it->is_regular_file(ec))
      entries.emplace_back(fs::last_write_time(it->path(), ec), it->path());
  if (entries.size() <= keep) return;
  std::sort(entries.begin(), entries.end(), [](auto& a, auto& b) { return a.first > b.first; });
  for (std::size_t i = keep; i < entries.size(); ++i) fs::remove(entries[i].second, ec);
}
} // namespace detail

/// Decodes sample i's inputs (per floats) into out: the spot check of a cache entry.
using DecodeOne = std::function<void(std::size_t i, float* out)>;

/// N x per floats, N = ds.samples.size(): from the cache entry of (ds, recipe) when there is a
/// good one (its checksum right and, with `decode_one`, its spot-checked rows equal to a fresh
/// decode), else `decode()`, which is then written into the cache. Errors of `decode` (a bad
/// image) propagate; problems of the cache itself are warnings (see the file comment).
inline std::vector<float> cached_inputs(const Dataset& ds, const std::string& recipe,
                                        std::size_t per, const InputCache& cache,
                                        const std::function<std::vector<float>()>& decode,
                                        const DecodeOne& decode_one = {}) {
  namespace fs = std::filesystem;
  if (cache.dir.empty()) return decode();
  const std::string key = input_cache_key(ds, recipe);
  Fnv1a fp;
  fp.add(key);
  const std::string path = cache.dir + "/" + fp.hex() + ".h5";
  const std::size_t n = ds.samples.size();
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    try {
      auto x = detail::read_cache_entry(path, key, n, per);
      if (decode_one) {
        std::vector<float> fresh(per);
        for (std::size_t i : detail::spot_check_rows(n, fp.h)) {
          decode_one(i, fresh.data());
          if (!std::equal(fresh.begin(), fresh.end(), x.begin() + std::ptrdiff_t(i * per)))
            throw Error(path + ": its row " + std::to_string(i) +
                        " differs from a fresh decode of " + ds.samples[i].path);
        }
      }
      fs::last_write_time(path, fs::file_time_type::clock::now(), ec); // most recently used
      if (cache.verbose)
        std::printf("read the inputs of %zu images from the cache %s\n", n, path.c_str());
      return x;
    } catch (const Error& e) {
      detail::cache_warning(e.what());
    }
  }
  std::vector<float> x = decode();
  if (x.size() != n * per)
    throw Error("cached_inputs: decode gave " + std::to_string(x.size()) + " values, expected " +
                std::to_string(n * per));
  try {
    fs::create_directories(cache.dir, ec);
    if (ec) throw Error(cache.dir + ": cannot create the cache directory (" + ec.message() + ")");
    io::check_writable(path);
    io::write_atomically(path, [&](const std::string& tmp) {
      h5::File f = h5::File::create(tmp);
      const hid_t r = f.id();
      h5::write_string_attr(r, "format", input_cache_format, path);
      h5::write_numeric_attrs<std::int64_t>(r, "version", {input_cache_version}, true, path);
      h5::write_string_attr(r, "x_checksum", input_cache_checksum(x), path);
      h5::write_array<std::uint8_t>(r, "key", {key.size()},
                                    reinterpret_cast<const std::uint8_t*>(key.data()), path);
      h5::write_array<float>(r, "x", {n, per}, x.data(), path);
      f.close();
    });
    // Use is ordered by times set here (the kernel's own stamps are a tick coarse).
    fs::last_write_time(path, fs::file_time_type::clock::now(), ec);
    detail::trim_cache(cache.dir, std::max<std::size_t>(cache.keep, 1));
    if (cache.verbose) std::printf("cached the inputs of %zu images in %s\n", n, path.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "warning: input cache: %s; the inputs were not cached\n", e.what());
  }
  return x;
}

} // namespace cacc::data
