#pragma once
/// \file
/// Foreign logs as named numeric columns: CSV exports (a header row; `,`, `;` or tab), MATLAB
/// `.mat` files (v5 and v7.3, through matio) and cacc's own logs (to resample them). `to_log.hpp`
/// makes a torque log of them.
///
/// The CSV reader is hand-written: Debian ships no maintained C++ CSV library, and a numeric log
/// needs only this much of CSV: one header row of names (optionally in double quotes), the same
/// number of fields on every row, numbers as std::from_chars reads them, an empty field or
/// `nan` as NaN. Every refusal names the file, the line and the column.
#include "cacc/core/error.hpp"
#include "cacc/io/log_file.hpp"

#include <fnmatch.h>
#include <matio.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace cacc::convert {

/// Columns of equal length, each with its name. A MATLAB matrix `tau` of K columns becomes the
/// columns `tau[0]` .. `tau[K-1]`; a struct field `data.tau` is named with its path.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::vector<std::size_t> lines; ///< CSV: the file line of each row (1-based), for messages

  std::size_t rows() const noexcept { return columns.empty() ? 0 : columns.front().size(); }
  /// Index of the column called `name`, or -1.
  long find(const std::string& name) const noexcept {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : long(it - names.begin());
  }
  /// The columns `name` stands for: itself, all of `name[0]`, `name[1]`, ... (a matrix), or, for
  /// a shell pattern (`tau_ext_*`, `j?`: fnmatch), every column it matches, in the file's order.
  std::vector<std::size_t> select(const std::string& name) const {
    std::vector<std::size_t> out;
    if (const long i = find(name); i >= 0) return {std::size_t(i)};
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i].rfind(name + "[", 0) == 0) out.push_back(i);
    if (out.empty() && name.find_first_of("*?[") != std::string::npos)
      for (std::size_t i = 0; i < names.size(); ++i)
        if (::fnmatch(name.c_str(), names[i].c_str(), 0) == 0) out.push_back(i);
    return out;
  }
  /// "a, b, c" (at most 12, then "...").
  std::string names_list() const {
    std::string s;
    for (std::size_t i = 0; i < names.size() && i < 12; ++i) s += (i ? ", " : "") + names[i];
    return names.size() > 12 ? s + ", ... (" + std::to_string(names.size()) + " columns)" : s;
  }
};

namespace detail {

inline std::string trim(std::string s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

inline std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  if (sep == ' ') { // white space: any run of spaces and tabs separates, none leads or trails
    std::size_t i = 0;
    for (;;) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) return out;
      const std::size_t e = line.find_first_of(" \t", i);
      out.push_back(trim(line.substr(i, e == std::string::npos ? std::string::npos : e - i)));
      if (e == std::string::npos) return out;
      i = e;
    }
  }
  std::size_t start = 0;
  for (;;) {
    const std::size_t p = line.find(sep, start);
    out.push_back(trim(line.substr(start, p == std::string::npos ? std::string::npos : p - start)));
    if (p == std::string::npos) return out;
    start = p + 1;
  }
}

/// The field separator of a first line: the more frequent of `,` and `;`; with neither, tab when
/// the fields are tab-separated only, white space (' ': runs of spaces and tabs) when spaces
/// separate them, else `,` (one column).
inline char separator_of(const std::string& header) {
  char best = 0;
  long most = 0;
  for (char c : {',', ';'})
    if (const long k = std::count(header.begin(), header.end(), c); k > most) most = k, best = c;
  if (best) return best;
  std::string bare; // the line without its quoted parts ("tau 1" is one name)
  bool quoted = false;
  for (char c : trim(header))
    if (c == '"')
      quoted = !quoted;
    else if (!quoted)
      bare += c;
  if (bare.find(' ') != std::string::npos) return ' ';
  return bare.find('\t') != std::string::npos ? '\t' : ',';
}

} // namespace detail

struct CsvOptions {
  /// The first row is column names; false: every row is data and the columns are named by their
  /// numbers from 1 ("1", "2", ...: what --time-column, --columns and --label-column then take,
  /// as cut and awk count).
  bool header = true;
};

/// Reads a CSV table: separated by commas, semicolons, tabs or white space (found from the first
/// line), CRLF or LF, a UTF-8 byte order mark skipped. Refuses a missing or empty file, a header
/// with an empty or repeated name (or one of numbers only: --no-header), a row with another
/// number of fields, a field that is no number (naming line and column).
inline Table read_csv(const std::string& path, const CsvOptions& opt = {}) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the file");
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) { // a byte order mark (spreadsheets write one): UTF-8's is skipped
      if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
      if (line.rfind("\xFF\xFE", 0) == 0 || line.rfind("\xFE\xFF", 0) == 0)
        throw Error(path + ": a UTF-16 text file; save it as UTF-8 (or ASCII) CSV");
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!detail::trim(line).empty()) break;
  }
  if (detail::trim(line).empty()) throw Error(path + ": empty file (expected a header row)");
  const char sep = detail::separator_of(line);
  Table t;
  t.names = detail::split(line, sep);
  std::string first_row;
  if (!opt.header) { // the first line is data: its fields are read below like any row's
    for (std::size_t i = 0; i < t.names.size(); ++i) t.names[i] = std::to_string(i + 1);
    first_row = line;
  }
  if (opt.header && t.names.size() > 0 &&
      std::all_of(t.names.begin(), t.names.end(), [](const std::string& n) {
        double v;
        return std::from_chars(n.data(), n.data() + n.size(), v).ec == std::errc();
      }))
    throw Error(path + " line " + std::to_string(line_no) +
                ": the first row is numbers; a header row of column names is needed (or "
                "--no-header: columns by number from 1)");
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    if (t.names[i].empty())
      throw Error(path + " line " + std::to_string(line_no) + ": column " + std::to_string(i + 1) +
                  " of the header has no name");
    if (std::find(t.names.begin(), t.names.begin() + long(i), t.names[i]) !=
        t.names.begin() + long(i))
      throw Error(path + " line " + std::to_string(line_no) + ": the column name '" + t.names[i] +
                  "' appears twice");
  }
  t.columns.resize(t.names.size());
  bool pending = !first_row.empty();
  while (pending || std::getline(in, line)) {
    if (pending)
      line = first_row, pending = false;
    else
      ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (detail::trim(line).empty()) continue;
    const auto fields = detail::split(line, sep);
    if (fields.size() != t.names.size())
      throw Error(path + " line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                  (opt.header ? " fields, the header has " : " fields, the first row has ") +
                  std::to_string(t.names.size()));
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string& f = fields[c];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!f.empty() && f != "nan" && f != "NaN" && f != "NAN") {
        const char* b = f.data() + (f.front() == '+' ? 1 : 0);
        const auto [p, ec] = std::from_chars(b, f.data() + f.size(), v);
        if (ec != std::errc() || p != f.data() + f.size())
          throw Error(path + " line " + std::to_string(line_no) + ", column '" + t.names[c] +
                      "': '" + f + "' is not a number");
      }
      t.columns[c].push_back(v);
    }
    t.lines.push_back(line_no);
  }
  if (t.rows() == 0) throw Error(path + ": a header but no rows");
  return t;
}

namespace detail {

struct MatClose {
  void operator()(mat_t* m) const noexcept { Mat_Close(m); }
};
struct VarFree {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};

template <class T>
double mat_value(const void* data, std::size_t i) {
  return double(static_cast<const T*>(data)[i]);
}

inline bool mat_numeric(const matvar_t* v) {
  switch (v->class_type) {
  case MAT_C_DOUBLE:
  case MAT_C_SINGLE:
  case MAT_C_INT8:
  case MAT_C_UINT8:
  case MAT_C_INT16:
  case MAT_C_UINT16:
  case MAT_C_INT32:
  case MAT_C_UINT32:
  case MAT_C_INT64:
  case MAT_C_UINT64:
    return v->data != nullptr && !v->isComplex;
  default:
    return false;
  }
}

inline double mat_at(const matvar_t* v, std::size_t i) {
  switch (v->class_type) {
  case MAT_C_DOUBLE:
    return mat_value<double>(v->data, i);
  case MAT_C_SINGLE:
    return mat_value<float>(v->data, i);
  case MAT_C_INT8:
    return mat_value<std::int8_t>(v->data, i);
  case MAT_C_UINT8:
    return mat_value<std::uint8_t>(v->data, i);
  case MAT_C_INT16:
    return mat_value<std::int16_t>(v->data, i);
  case MAT_C_UINT16:
    return mat_value<std::uint16_t>(v->data, i);
  case MAT_C_INT32:
    return mat_value<std::int32_t>(v->data, i);
  case MAT_C_UINT32:
    return mat_value<std::uint32_t>(v->data, i);
  case MAT_C_INT64:
    return mat_value<std::int64_t>(v->data, i);
  default:
    return mat_value<std::uint64_t>(v->data, i);
  }
}

/// A numeric 1-D or 2-D variable as columns of `t` (a matrix of R rows x K columns gives K
/// columns of R values, MATLAB's column-major order); other variables (cells, strings, complex,
/// sparse, N-D) are skipped. Struct fields are added with their path (one level of structs of
/// size 1, as `data.tau`).
inline void add_mat_variable(Table& t, const matvar_t* v, const std::string& name,
                             std::vector<std::string>& skipped, int depth = 0) {
  if (v->class_type == MAT_C_STRUCT && depth < 2 && v->rank == 2 && v->dims[0] * v->dims[1] == 1) {
    const unsigned n = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(v));
    char* const* fields = Mat_VarGetStructFieldnames(v);
    for (unsigned k = 0; k < n; ++k)
      if (const matvar_t* f = Mat_VarGetStructFieldByIndex(const_cast<matvar_t*>(v), k, 0))
        add_mat_variable(t, f, name + "." + fields[k], skipped, depth + 1);
    return;
  }
  if (!mat_numeric(v) || v->rank != 2 || v->dims[0] * v->dims[1] == 0) {
    skipped.push_back(name);
    return;
  }
  const std::size_t r = v->dims[0], k = v->dims[1];
  if (r == 1 || k == 1) { // a vector, either way round
    t.names.push_back(name);
    t.columns.emplace_back(r * k);
    for (std::size_t i = 0; i < r * k; ++i) t.columns.back()[i] = mat_at(v, i);
    return;
  }
  // Samples run along the longer dimension: R x K (R > K) is K channels of R samples, K x R the
  // same turned around.
  const bool by_column = r >= k;
  const std::size_t channels = by_column ? k : r, samples = by_column ? r : k;
  for (std::size_t c = 0; c < channels; ++c) {
    t.names.push_back(name + "[" + std::to_string(c) + "]");
    t.columns.emplace_back(samples);
    for (std::size_t i = 0; i < samples; ++i)
      t.columns.back()[i] = mat_at(v, by_column ? i + c * r : c + i * r);
  }
}

inline void quiet_matio(int, char*) {} // matio's own messages: cacc reports its own

} // namespace detail

/// Reads the numeric variables of a MATLAB file (v5 or v7.3) as a table. A matrix's samples run
/// along its longer dimension (R x K with R > K: K channels of R samples; K x R likewise). All
/// columns must be equally long (the message names one that is not).
inline Table read_mat(const std::string& path) {
  Mat_LogInitFunc("cacc", detail::quiet_matio);
  std::unique_ptr<mat_t, detail::MatClose> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    if (!std::ifstream(path)) throw Error(path + ": cannot open the file");
    throw Error(path + ": not a MATLAB .mat file matio can read (v4, v5, v7.3)");
  }
  Table t;
  std::vector<std::string> skipped;
  // Each variable's header first: matio allocates what the header says before it reads a byte,
  // so a corrupt header (terabytes) would take the process down (found by fuzzing). A variable
  // holds at most what its share of the file inflates to (zlib: at most 1 032 to 1).
  std::error_code ec;
  const double file_bytes = double(std::filesystem::file_size(path, ec));
  std::vector<std::string> names;
  while (matvar_t* raw = Mat_VarReadNextInfo(mat.get())) {
    std::unique_ptr<matvar_t, detail::VarFree> info(raw);
    const std::string name = info->name ? info->name : "";
    double elements = 1;
    for (int d = 0; d < info->rank && info->dims; ++d) elements *= double(info->dims[d]);
    const double bytes =
        elements * double(std::max<std::size_t>(Mat_SizeOfClass(info->class_type), 1));
    if (!(bytes <= 1032.0 * file_bytes + 4096))
      throw Error(path + ": variable " + (name.empty() ? "?" : name) + " claims " +
                  std::to_string(std::uint64_t(elements)) +
                  " values, more than the file can hold (corrupt?)");
    names.push_back(name);
  }
  for (const auto& name : names) {
    if (name.empty()) {
      skipped.push_back("a variable without a name");
      continue;
    }
    std::unique_ptr<matvar_t, detail::VarFree> v(Mat_VarRead(mat.get(), name.c_str()));
    if (!v) throw Error(path + ": variable " + name + " cannot be read (corrupt?)");
    detail::add_mat_variable(t, v.get(), name, skipped);
  }
  if (t.names.empty())
    throw Error(path + ": no numeric 1-D or 2-D variable" +
                (skipped.empty() ? std::string() : " (skipped: " + skipped.front() + ", ...)"));
  // The length most columns share is the log's; a K x R matrix was read as R columns of K values.
  std::size_t n = 0;
  for (const auto& c : t.columns) n = std::max(n, c.size());
  for (std::size_t i = 0; i < t.names.size(); ++i)
    if (t.columns[i].size() != n)
      throw Error(path + ": variable " + t.names[i] + " has " +
                  std::to_string(t.columns[i].size()) + " values, others " + std::to_string(n) +
                  " (a matrix must hold one sample per row, or one per column)");
  return t;
}

/// A cacc log as a table (to resample it): `time_ms`, one column per joint named by its joint
/// name, and `label` when it has labels.
inline Table table_of(const io::TorqueLog& log) {
  Table t;
  t.names.push_back("time_ms");
  t.columns.emplace_back(log.time_ms.begin(), log.time_ms.end());
  for (std::size_t j = 0; j < log.joints(); ++j) {
    std::string name = log.joint_names[j];
    if (name.empty() || name == "time_ms" || name == "label" ||
        std::find(t.names.begin(), t.names.end(), name) != t.names.end())
      name = "joint" + std::to_string(log.joint_ids[j]);
    t.names.push_back(name);
    t.columns.emplace_back(log.samples());
    for (std::size_t i = 0; i < log.samples(); ++i) t.columns.back()[i] = log.at(i, j);
  }
  if (!log.label.empty()) {
    t.names.push_back("label");
    t.columns.emplace_back(log.label.begin(), log.label.end());
  }
  return t;
}

} // namespace cacc::convert
