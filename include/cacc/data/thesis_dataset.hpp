#pragma once
/// \file
/// Datasets in the thesis's format (docs/dataset-format.md): `labels.csv` (ClassId;Label),
/// `<Split>.csv` (Width;Height;ClassId;Path, ';'-separated, one header line), images under the
/// dataset directory, named `window_tau_ext_<joint>_spec_<ms>[_<k>].png`. Every problem is
/// reported with the file and line it comes from.
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace cacc::data {

/// Where a window comes from, parsed from its file name.
struct WindowName {
  int joint = -1;
  std::int64_t ms = -1;
  int recording = 0; ///< the `_<k>` suffix: another recording of the same joint and millisecond
};

/// `window_tau_ext_17_spec_15900.png` -> {17, 15900, 0}; `..._15900_2.png` -> {17, 15900, 2}.
inline std::optional<WindowName> parse_window_name(const std::string& file) {
  static const std::regex re(R"(window_tau_ext_(\d+)_spec_(\d+)(?:_(\d+))?\.png)");
  std::smatch m;
  const std::string base = std::filesystem::path(file).filename().string();
  if (!std::regex_match(base, m, re)) return std::nullopt;
  // The digits are checked by the pattern; a number too large for its field is no window name.
  const auto joint = integer_of<int>(m[1].str());
  const auto ms = integer_of<std::int64_t>(m[2].str());
  const auto recording = m[3].matched ? integer_of<int>(m[3].str()) : std::optional<int>(0);
  if (!joint || !ms || !recording) return std::nullopt;
  return WindowName{*joint, *ms, *recording};
}

inline std::string window_file_name(int joint, std::int64_t ms) {
  return "window_tau_ext_" + std::to_string(joint) + "_spec_" + std::to_string(ms) + ".png";
}

struct Sample {
  std::string path; ///< absolute or relative to the working directory
  int class_id = -1;
  int width = 0, height = 0;
  WindowName window; ///< joint -1 when the name does not follow the pattern
};

struct Dataset {
  std::vector<std::string> class_names; ///< index = class id
  std::vector<Sample> samples;
  std::vector<std::size_t> class_counts() const {
    std::vector<std::size_t> c(class_names.size(), 0);
    for (const auto& s : samples) ++c[std::size_t(s.class_id)];
    return c;
  }
};

namespace detail {
inline std::vector<std::string> split_line(const std::string& line, char sep = ';') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(f);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  for (auto& x : out)
    if (!x.empty() && x.back() == '\r') x.pop_back();
  return out;
}
inline int to_int(const std::string& s, const std::string& where) {
  if (const auto v = integer_of<int>(s)) return *v;
  throw Error(where + ": '" + s + "' is not an integer");
}
} // namespace detail

/// labels.csv: ClassId;Label. Class ids must be 0..K-1.
inline std::vector<std::string> read_labels(const std::string& dir) {
  const std::string path = dir + "/labels.csv";
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  std::map<int, std::string> names;
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + " line " + std::to_string(n);
    const auto f = detail::split_line(line);
    if (f.size() != 2) throw Error(where + ": expected ClassId;Label");
    const int id = detail::to_int(f[0], where);
    if (id < 0 || names.count(id))
      throw Error(where + ": class id " + f[0] + " is negative or repeated");
    names[id] = f[1];
  }
  std::vector<std::string> out;
  for (auto& [id, name] : names) {
    if (id != int(out.size()))
      throw Error(path + ": class ids must be 0.." + std::to_string(names.size() - 1));
    out.push_back(name);
  }
  if (out.empty()) throw Error(path + ": no classes");
  return out;
}

/// Reads `<dir>/<split>.csv` and checks every row: known class id, existing image. Images are not
/// decoded here (see data::load_tensors); `require_all_classes` refuses empty classes.
inline Dataset read_thesis_dataset(const std::string& dir, const std::string& split = "Train",
                                   bool require_all_classes = true) {
  Dataset d;
  d.class_names = read_labels(dir);
  const std::string path = dir + "/" + split + ".csv";
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (split '" + split + "' of dataset " + dir + ")");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty file");
  const auto header = detail::split_line(line);
  if (header.size() < 2 || header[header.size() - 2] != "ClassId" || header.back() != "Path")
    throw Error(path + " line 1: expected a header ending in ClassId;Path");
  const bool has_size = header.size() >= 4 && header[0] == "Width" && header[1] == "Height";
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + " line " + std::to_string(n);
    const auto f = detail::split_line(line);
    if (f.size() != header.size())
      throw Error(where + ": expected " + std::to_string(header.size()) + " fields");
    Sample s;
    s.class_id = detail::to_int(f[f.size() - 2], where);
    if (s.class_id < 0 || s.class_id >= int(d.class_names.size()))
      throw Error(where + ": unknown class id " + f[f.size() - 2] + " (labels.csv has 0.." +
                  std::to_string(d.class_names.size() - 1) + ")");
    // A row names a file of the dataset: never one outside it (an absolute path, or up through
    // ..), which a program would read and copy into its outputs.
    const std::filesystem::path rel(f.back());
    if (rel.is_absolute() ||
        std::any_of(rel.begin(), rel.end(), [](const auto& p) { return p == ".."; }))
      throw Error(where + ": " + f.back() +
                  ": a path outside the dataset (absolute, or up through ..) is refused");
    s.path = dir + "/" + f.back();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(s.path, ec))
      throw Error(where + ": " + f.back() + ": no such file");
    if (has_size) {
      // 0 means "no size" to the image check, so a row must not be able to say it.
      s.width = detail::to_int(f[0], where), s.height = detail::to_int(f[1], where);
      if (s.width < 1 || s.height < 1 || s.width > 65535 || s.height > 65535)
        throw Error(where + ": image size " + f[0] + "x" + f[1] + " is not in 1..65535");
    }
    if (auto w = parse_window_name(s.path)) s.window = *w;
    d.samples.push_back(std::move(s));
  }
  if (d.samples.empty()) throw Error(path + ": no samples");
  if (require_all_classes) {
    const auto counts = d.class_counts();
    for (std::size_t c = 0; c < counts.size(); ++c)
      if (counts[c] == 0)
        throw Error(path + ": class " + std::to_string(c) + " (" + d.class_names[c] +
                    ") has no samples");
  }
  return d;
}

} // namespace cacc::data
