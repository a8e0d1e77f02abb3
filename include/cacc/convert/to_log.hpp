#pragma once
/// \file
/// A table of a foreign log (table.hpp) as a cacc torque log (docs/log-format.md): the time
/// column, the torque columns and the labels chosen by name, the timing of a real recording
/// repaired, optionally resampled to another rate. What is done with real logs' timing
/// (docs/log-format.md, "Converting a lab's own logs"):
///
/// - time going back by more than half a period: refused, naming the line (less is jitter);
/// - a duplicated stamp (or two stamps within one period that land on the same grid point): the
///   first row is kept, the others dropped and counted;
/// - jitter: every stamp is put on the nominal grid t0 + k / rate (the rate fitted to the stamps
///   and rounded to the nearest multiple of 100, 10 or 1 Hz within 0.5 %, or given), the largest
///   deviation reported;
/// - gaps: up to `fill_gaps_ms` filled by linear interpolation (the label of the sample before
///   it), longer ones kept as gaps in time_ms (no window spans them);
/// - resampling (`resample_hz`): each gap-free stretch through libsoxr (resample.hpp), labels of
///   the nearest input sample.
#include "cacc/convert/resample.hpp"
#include "cacc/convert/table.hpp"
#include "cacc/core/error.hpp"
#include "cacc/core/parse.hpp"
#include "cacc/io/log_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace cacc::convert {

enum class TimeUnit { automatic, seconds, milliseconds, microseconds, nanoseconds };

/// The slowest log cacc converts: one sample a 100 ms window. Below it no window can be cut, and
/// resampling up from it would be a runaway (nanosecond stamps read as milliseconds made a 10^6x
/// upsample and std::bad_alloc).
inline constexpr double min_rate_hz = 10;

struct ConvertOptions {
  std::string time_column; ///< empty: a column called time, t, timestamp, time_s, time_ms
  TimeUnit time_unit = TimeUnit::automatic;
  std::vector<std::string>
      columns;              ///< torque columns (a matrix's name: all of it); empty: the rest
  std::string label_column; ///< per-row class 0-3
  std::vector<io::LogEvent> events; ///< labels from events instead (read_events)
  double rate_hz = 0;               ///< the rate; without a time column it is needed
  double resample_hz = 0;           ///< 0: keep the rate
  double fill_gaps_ms = 10;         ///< gaps up to this long are interpolated
  std::vector<int> joint_ids;       ///< default 0 .. J-1
  /// Stamps that go back (by more than half a period) or repeat (onto a grid point a row
  /// already holds) are put on the next grid point instead of refused or dropped: every row is
  /// a sample, the clock that stamped it is what failed (cacc-convert --time-repair).
  bool time_repair = false;
  /// The class id (0-3) of each label value of the label column (parse_label_map); a value it
  /// lacks is refused. Default: the values are the class ids (0 No Contact, 1 Contact, 2
  /// Collision, 3 Collision during a contact).
  std::map<int, int> label_map{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  ClassSet classes = ClassSet::three; ///< the log's class set (two: its labels are 0 and 2)
};

/// The class of a --label-map name: no_contact (or none, 0), contact (1), collision (2).
inline int class_of_name(std::string n, const std::string& where) {
  for (auto& c : n) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (auto& c : n)
    if (c == ' ' || c == '-') c = '_';
  if (n == "no_contact" || n == "none" || n == "0") return 0;
  if (n == "contact" || n == "1") return 1;
  if (n == "collision" || n == "2") return 2;
  throw Error(where + ": '" + n + "' is no class (no_contact, contact, collision)");
}

/// `items` ("1=collision", or several, each or comma-separated) over the default map
/// 0=no_contact,1=contact,2=collision: each value given takes the class given, and a class no
/// value maps to is left out. Sets o.label_map and o.classes: two (No Contact, Collision) when no
/// value is Contact, else three; `classes` ("two", "three"; empty: as the map says) says it
/// outright (two with a value mapped to Contact is refused). Errors begin with --label-map.
inline void parse_label_map(ConvertOptions& o, const std::vector<std::string>& items,
                            const std::string& classes) {
  std::map<int, int> m{{0, 0}, {1, 1}, {2, 2}};
  for (const auto& item : items) {
    std::size_t at = 0;
    while (at <= item.size()) {
      const std::size_t end = std::min(item.find(',', at), item.size());
      const std::string one = item.substr(at, end - at);
      at = end + 1;
      if (one.empty()) continue;
      const std::size_t eq = one.find('=');
      if (eq == std::string::npos || eq == 0)
        throw Error("--label-map: '" + one + "' is not VALUE=CLASS (e.g. 1=collision)");
      const long long v = parse_integer(one.substr(0, eq), "--label-map: value");
      if (v < 0 || v > 255)
        throw Error("--label-map: value " + one.substr(0, eq) + " is not 0-255");
      m[int(v)] = class_of_name(one.substr(eq + 1), "--label-map");
    }
  }
  const bool contact = std::any_of(m.begin(), m.end(), [](auto& kv) { return kv.second == 1; });
  if (classes == "two" && contact)
    throw Error("--classes two: --label-map maps a value to contact (two classes are no_contact "
                "and collision)");
  if (!classes.empty() && classes != "two" && classes != "three")
    throw Error("--classes: '" + classes + "' is neither two nor three");
  o.classes = classes == "three" ? ClassSet::three
              : classes == "two" ? ClassSet::two
              : contact          ? ClassSet::three
                                 : ClassSet::two;
  // (3, Collision during a contact: a Collision of its own in three classes, a Collision in two)
  m.emplace(3, o.classes == ClassSet::three ? 3 : 2);
  o.label_map = std::move(m);
}

/// What the conversion found and did, for the one-screen report.
struct ConvertReport {
  std::string time_column = "(none)", time_unit;
  std::vector<std::string> torque_columns;
  std::size_t rows = 0, duplicates = 0, gaps_filled = 0, samples_filled = 0, gaps_kept = 0;
  std::size_t repaired = 0; ///< stamps time_repair moved onto the grid
  double rate_hz = 0, out_rate_hz = 0, max_jitter_ms = 0, longest_gap_kept_ms = 0;
  std::size_t non_finite = 0;
  std::size_t events = 0, events_outside = 0; ///< --events rows, and those with no sample inside
};

namespace detail {

/// "5", "0.5": a value as the file had it.
inline std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

inline std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

inline std::string hz(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%g Hz", v);
  return buf;
}

inline std::string row_name(const Table& t, std::size_t i) {
  return i < t.lines.size() ? "line " + std::to_string(t.lines[i]) : "row " + std::to_string(i + 1);
}

inline double median_step(const std::vector<double>& t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  return d[d.size() / 2];
}

/// The sampling period: each stamp's grid index counted up from its step to the one before
/// (rounded in units of the median step: a duplicate adds 0, a gap its missing samples), then
/// the least-squares slope of stamps against indices. Jitter cancels in the fit, not in a
/// median of steps.
inline double period_of(const std::vector<double>& t) {
  const double m = median_step(t);
  if (!(m > 0)) return m;
  double k = 0, sk = 0, st = 0, skk = 0, skt = 0;
  const double n = double(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i) k += std::max(0.0, std::round((t[i] - t[i - 1]) / m));
    sk += k, st += t[i] - t[0], skk += k * k, skt += k * (t[i] - t[0]);
  }
  const double den = n * skk - sk * sk;
  return den > 0 ? (n * skt - sk * st) / den : m;
}

} // namespace detail

/// Events from a CSV file with columns start_ms and end_ms (or start_s and end_s) and class
/// (0-3); other columns are ignored. Refuses an end before its start and an unknown class.
inline std::vector<io::LogEvent> read_events(const std::string& path) {
  const Table t = read_csv(path);
  double scale = 1;
  long s = t.find("start_ms"), e = t.find("end_ms");
  if (s < 0 && e < 0) s = t.find("start_s"), e = t.find("end_s"), scale = 1000;
  const long c = t.find("class");
  if (s < 0 || e < 0 || c < 0)
    throw Error(path +
                ": an events file needs the columns start_ms, end_ms (or start_s, end_s) "
                "and class; it has " +
                t.names_list());
  std::vector<io::LogEvent> out;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    const double a = t.columns[std::size_t(s)][i] * scale, b = t.columns[std::size_t(e)][i] * scale,
                 k = t.columns[std::size_t(c)][i];
    const std::string where = path + " " + detail::row_name(t, i);
    if (!std::isfinite(a) || !std::isfinite(b) || b <= a)
      throw Error(where + ": an event needs a start before its end");
    if (!(k == 1 || k == 2 || k == 3))
      throw Error(where + ": class " + std::to_string(k) +
                  " is not 1 (Contact), 2 (Collision) or 3");
    out.push_back({std::llround(a), std::llround(b), std::uint8_t(k), -1, 0.0,
                   "from " + path + " " + detail::row_name(t, i)});
  }
  return out;
}

/// The torque log of `t`; `where` names the input in messages. Throws on what cannot be made
/// into a log (unknown columns, time going back, a rate whose stamps are not whole ms, ...).
inline io::TorqueLog to_log(const Table& t, const ConvertOptions& o, const std::string& where,
                            ConvertReport* report = nullptr) {
  ConvertReport r;
  r.rows = t.rows();
  // --- which columns ---
  long time_col = -1;
  if (!o.time_column.empty()) {
    time_col = t.find(o.time_column);
    if (time_col < 0)
      throw Error(where + ": no column '" + o.time_column +
                  "' for --time-column (columns: " + t.names_list() + ")");
  } else {
    for (std::size_t i = 0; i < t.names.size() && time_col < 0; ++i)
      for (const char* n :
           {"time", "t", "timestamp", "time_s", "time_ms", "time_us", "time_ns", "times"})
        if (detail::lower(t.names[i]) == n) time_col = long(i);
  }
  long label_col = -1;
  if (!o.label_column.empty()) {
    label_col = t.find(o.label_column);
    if (label_col < 0)
      throw Error(where + ": no column '" + o.label_column +
                  "' for --label-column (columns: " + t.names_list() + ")");
    if (!o.events.empty()) throw Error(where + ": labels from a column or from events, not both");
  }
  std::vector<std::size_t> cols;
  if (o.columns.empty()) {
    // Everything but time and labels: a column named like a label (label, collision, contact)
    // is never taken for a joint's torque unless --columns names it.
    for (std::size_t i = 0; i < t.names.size(); ++i) {
      const std::string n = detail::lower(t.names[i]);
      const bool label_like =
          n == "label" || n == "labels" || n == "collision" || n == "contact" || n == "class";
      if (long(i) != time_col && long(i) != label_col && !label_like) cols.push_back(i);
    }
  } else {
    for (const auto& name : o.columns) {
      const auto sel = t.select(name);
      if (sel.empty())
        throw Error(where + ": no column '" + name + "' for --columns (columns: " + t.names_list() +
                    ")");
      cols.insert(cols.end(), sel.begin(), sel.end());
    }
  }
  if (cols.empty())
    throw Error(where + ": no torque column left (columns: " + t.names_list() + ")");
  for (std::size_t c : cols) r.torque_columns.push_back(t.names[c]);
  if (!o.joint_ids.empty() && o.joint_ids.size() != cols.size())
    throw Error(where + ": " + std::to_string(o.joint_ids.size()) + " --joint-ids for " +
                std::to_string(cols.size()) + " torque columns");
  for (std::size_t j = 0; j < o.joint_ids.size(); ++j)
    if (std::find(o.joint_ids.begin(), o.joint_ids.begin() + std::ptrdiff_t(j), o.joint_ids[j]) !=
        o.joint_ids.begin() + std::ptrdiff_t(j))
      throw Error("--joint-ids: " + std::to_string(o.joint_ids[j]) +
                  " is given twice (every torque column is one joint)");
  const std::size_t J = cols.size(), n = t.rows();

  // --- time in ms ---
  std::vector<double> tm(n);
  if (time_col >= 0) {
    const auto& tc = t.columns[std::size_t(time_col)];
    const std::string name = detail::lower(t.names[std::size_t(time_col)]);
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(tc[i]))
        throw Error(where + " " + detail::row_name(t, i) + ": the time is not a number");
    TimeUnit unit = o.time_unit;
    if (unit == TimeUnit::automatic) {
      if (detail::ends_with(name, "_us"))
        unit = TimeUnit::microseconds;
      else if (detail::ends_with(name, "_ns"))
        unit = TimeUnit::nanoseconds;
      else if (detail::ends_with(name, "ms"))
        unit = TimeUnit::milliseconds;
      else if (detail::ends_with(name, "_s"))
        unit = TimeUnit::seconds;
      else {
        const double step = detail::median_step(tc);
        unit = step < 0.5 ? TimeUnit::seconds : TimeUnit::milliseconds;
        // Read as ms, a step of 100 ms or more is below any rate cacc can use: the stamps are
        // more likely microseconds or nanoseconds (1 kHz in us steps by 1000) - not guessed.
        if (step > 1000.0 / min_rate_hz)
          throw Error(where + ": the time column '" + t.names[std::size_t(time_col)] +
                      "' steps by " + std::to_string(step) +
                      " (median): read as ms that is below " + detail::hz(min_rate_hz) +
                      "; say its unit: --time-unit s, ms, us or ns");
      }
    }
    const double scale = unit == TimeUnit::seconds        ? 1000
                         : unit == TimeUnit::microseconds ? 1e-3
                         : unit == TimeUnit::nanoseconds  ? 1e-6
                                                          : 1;
    for (std::size_t i = 0; i < n; ++i) tm[i] = tc[i] * scale;
    r.time_column = t.names[std::size_t(time_col)];
    r.time_unit = unit == TimeUnit::seconds        ? "s"
                  : unit == TimeUnit::microseconds ? "us"
                  : unit == TimeUnit::nanoseconds  ? "ns"
                                                   : "ms";
  } else {
    if (!(o.rate_hz > 0))
      throw Error(where +
                  ": no time column (time, t, timestamp, time_s, time_ms, time_us, time_ns; or "
                  "--time-column) and no --rate-hz");
    for (std::size_t i = 0; i < n; ++i) tm[i] = double(i) * 1000.0 / o.rate_hz;
  }
  // --- the rate and the grid ---
  double rate = o.rate_hz;
  if (!(rate > 0)) {
    const double step = detail::period_of(tm);
    if (!(step > 0)) throw Error(where + ": every row has the same time: no rate");
    rate = 1000.0 / step;
    // A robot's rate is a round number: the nearest multiple of 100, 10 or 1 Hz within 0.5 %.
    for (double unit : {100.0, 10.0, 1.0})
      if (const double r0 = std::round(rate / unit) * unit;
          r0 > 0 && std::abs(r0 - rate) <= 0.005 * rate) {
        rate = r0;
        break;
      }
  }
  if (!(rate >= min_rate_hz))
    throw Error(where + ": " + detail::hz(rate) + " is below " + detail::hz(min_rate_hz) +
                ", the slowest log cacc converts (one sample a 100 ms window); is the time "
                "column in another unit (--time-unit s, ms, us or ns)?");
  r.rate_hz = rate;
  const double period = 1000.0 / rate;
  // The grid's origin: the first stamp, moved by the median deviation of all stamps from the
  // grid it starts (so that a jittered first stamp does not shift every other one).
  double t0 = tm[0];
  {
    std::vector<double> dev(n);
    for (std::size_t i = 0; i < n; ++i)
      dev[i] = tm[i] - t0 - double(std::llround((tm[i] - t0) / period)) * period;
    std::nth_element(dev.begin(), dev.begin() + long(n / 2), dev.end());
    t0 += dev[n / 2];
  }
  // A step back within half a period is jitter (the two rows meet on one grid point below).
  for (std::size_t i = 1; i < n && !o.time_repair; ++i)
    if (tm[i] < tm[i - 1] - 0.5 * period)
      throw Error(where + " " + detail::row_name(t, i) + ": the time goes back (from " +
                  std::to_string(tm[i - 1]) + " to " + std::to_string(tm[i]) +
                  " ms; --time-repair puts such stamps on the next grid point)");
  std::vector<long long> k; // grid index of each kept row
  std::vector<std::size_t> row;
  for (std::size_t i = 0; i < n; ++i) {
    long long g = std::llround((tm[i] - t0) / period);
    if (!k.empty() && g <= k.back()) {
      if (o.time_repair) { // the next grid point: the sample after the last one
        k.push_back(k.back() + 1), row.push_back(i);
        ++r.repaired;
        continue;
      }
      ++r.duplicates;
      continue;
    }
    r.max_jitter_ms = std::max(r.max_jitter_ms, std::abs(tm[i] - t0 - double(g) * period));
    k.push_back(g), row.push_back(i);
  }

  // --- labels of the kept rows ---
  std::vector<std::uint8_t> lab;
  if (label_col >= 0) {
    for (std::size_t i : row) {
      const double v = t.columns[std::size_t(label_col)][i];
      const auto c =
          v >= 0 && v <= 255 && v == std::floor(v) ? o.label_map.find(int(v)) : o.label_map.end();
      if (c == o.label_map.end()) {
        std::string values;
        for (const auto& [k, _] : o.label_map)
          values += (values.empty() ? "" : ", ") + std::to_string(k);
        throw Error(where + " " + detail::row_name(t, i) + ", column '" + o.label_column +
                    "': " + "label " + detail::number(v) + " is not a label value (" + values +
                    "; --label-map gives others)");
      }
      lab.push_back(std::uint8_t(c->second));
    }
  }

  // --- segments: gap-free stretches on the grid, short gaps filled ---
  struct Segment {
    long long k0;
    std::vector<double> tau; // frames x J
    std::vector<std::uint8_t> label;
  };
  std::vector<Segment> segs;
  for (std::size_t m = 0; m < k.size(); ++m) {
    const std::size_t i = row[m];
    // (in double first: grid indices of absurd stamps, e.g. LLONG_MIN from llround of a huge
    // value, overflowed the subtraction; found by fuzz_mat_log)
    const double gap = m ? double(k[m]) - double(k[m - 1]) - 1 : 0;
    if (m == 0 || gap * period > o.fill_gaps_ms) {
      if (m) ++r.gaps_kept, r.longest_gap_kept_ms = std::max(r.longest_gap_kept_ms, gap * period);
      segs.push_back({k[m], {}, {}});
    } else if (const auto missing = static_cast<long long>(gap); missing > 0) {
      ++r.gaps_filled, r.samples_filled += std::size_t(missing);
      auto& s = segs.back();
      const std::size_t prev = s.tau.size() - J;
      for (long long g = 1; g <= missing; ++g) {
        const double w = double(g) / double(missing + 1);
        for (std::size_t j = 0; j < J; ++j)
          s.tau.push_back((1 - w) * s.tau[prev + j] + w * t.columns[cols[j]][i]);
        if (!lab.empty()) s.label.push_back(s.label.back());
      }
    }
    auto& s = segs.back();
    for (std::size_t j = 0; j < J; ++j) {
      const double v = t.columns[cols[j]][i];
      if (!std::isfinite(v)) ++r.non_finite;
      s.tau.push_back(v);
    }
    if (!lab.empty()) s.label.push_back(lab[m]);
  }

  // --- the output grid, resampled or not ---
  const double out_rate = o.resample_hz > 0 ? o.resample_hz : rate;
  r.out_rate_hz = out_rate;
  const double out_period = 1000.0 / out_rate;
  if (out_period < 1.0 - 1e-9)
    throw Error(where + ": " + detail::hz(out_rate) +
                ": a log's time_ms is in whole "
                "milliseconds, so its rate can be at most 1000 Hz (use --resample-hz 1000)");
  io::TorqueLog log;
  log.sample_rate_hz = out_rate;
  for (std::size_t j = 0; j < J; ++j) {
    log.joint_ids.push_back(o.joint_ids.empty() ? int(j) : o.joint_ids[j]);
    log.joint_names.push_back(t.names[cols[j]]);
  }
  for (const auto& s : segs) {
    const std::size_t frames = s.tau.size() / J;
    const double start = t0 + double(s.k0) * period;
    if (out_rate == rate) {
      for (std::size_t f = 0; f < frames; ++f)
        log.time_ms.push_back(std::llround(start + double(f) * period));
      log.tau.insert(log.tau.end(), s.tau.begin(), s.tau.end());
      log.label.insert(log.label.end(), s.label.begin(), s.label.end());
      continue;
    }
    for (double v : s.tau)
      if (!std::isfinite(v))
        throw Error(where + ": NaN or infinite torques cannot be resampled; fill or drop them "
                            "first");
    const auto out = [&] {
      try {
        return resample(s.tau, J, rate, out_rate);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
    }();
    const std::size_t m = out.size() / J;
    for (std::size_t f = 0; f < m; ++f) {
      log.time_ms.push_back(std::llround(start + double(f) * out_period));
      if (!s.label.empty()) {
        const auto src =
            std::min(frames - 1, std::size_t(std::llround(double(f) * out_period / period)));
        log.label.push_back(s.label[src]);
      }
    }
    log.tau.insert(log.tau.end(), out.begin(), out.end());
  }
  for (std::size_t i = 1; i < log.time_ms.size(); ++i)
    if (log.time_ms[i] <= log.time_ms[i - 1])
      throw Error(where + ": the stamps at " + detail::hz(out_rate) +
                  " do not fall on distinct milliseconds");
  if (!o.events.empty()) {
    log.label.assign(log.time_ms.size(), 0);
    r.events = o.events.size();
    for (const auto& e : o.events) {
      const std::size_t first = log.index_at(e.start_ms);
      r.events_outside += first == log.samples() || log.time_ms[first] >= e.end_ms;
      for (std::size_t i = log.index_at(e.start_ms); i < log.samples() && log.time_ms[i] < e.end_ms;
           ++i)
        log.label[i] = std::max(log.label[i], e.cls);
    }
    log.events = o.events;
  }
  log.classes = o.classes;
  if (o.classes == ClassSet::two)
    for (auto& y : log.label)
      if (y & 1) throw Error(where + ": a Contact label in a log of two classes (--classes two)");
  if (report) *report = r;
  return log;
}

} // namespace cacc::convert
