#pragma once
/// \file
/// Torque logs (docs/log-format.md): /tau_ext float64 [N, J] in Nm with attributes
/// sample_rate_hz, joint_names, joint_ids; /time_ms int64 [N]; optional /label uint8 [N]
/// (0 No Contact, 1 Contact, 2 Collision, 3 Contact+Collision), /joint_label uint8 [N, J] and
/// /events. The reader also takes
/// any 2-D numeric dataset by path, and a subset of its columns, so a lab's own logs load as they
/// are.
#include "cacc/core/error.hpp"
#include "cacc/core/torque_log.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/hdf5.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cacc::io {

// The log in memory (TorqueLog, LogEvent) is core/torque_log.hpp's: code that only reads logs
// (the baselines) needs no HDF5.
using cacc::LogEvent;
using cacc::TorqueLog;

/// What to do with NaN or infinite torques.
enum class NonFinite {
  error, ///< refuse the log, naming the first bad sample (default)
  hold,  ///< replace by the joint's last finite value (the first finite one for a leading run)
  keep,  ///< keep them: for the real-time loop, which holds them itself and reports the ticks as
         ///< sensor faults (replaced at read time, a fault never reached it)
};

struct LogReadOptions {
  std::string signal = "/tau_ext"; ///< any 2-D numeric dataset [N, J]
  std::vector<int> columns;        ///< columns to keep (by index); empty: all
  double sample_rate_hz = 0;       ///< used when the dataset has no sample_rate_hz (0: 1000)
  NonFinite non_finite = NonFinite::error;
  bool joint_state = true; ///< read /q and /qd when the log has them (false: left empty)
  /// Only the samples with start_ms <= time_ms < end_ms: the rest is never read into memory (a
  /// minute replayed out of an hour's log). Checks that concern the whole log (time_ms rising,
  /// the datasets' shapes) still cover all of it; the non-finite policy sees the slice.
  std::optional<std::int64_t> start_ms, end_ms;
};

namespace detail {
struct EventRecord {
  std::int64_t start_ms, end_ms;
  std::uint8_t cls;
  std::int32_t link;
  double peak_force_n;
  char* description;
};
inline h5::Handle event_type() {
  h5::Handle str(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(str.get(), H5T_VARIABLE);
  H5Tset_cset(str.get(), H5T_CSET_UTF8);
  h5::Handle t(H5Tcreate(H5T_COMPOUND, sizeof(EventRecord)), H5Tclose);
  H5Tinsert(t.get(), "start_ms", HOFFSET(EventRecord, start_ms), H5T_NATIVE_INT64);
  H5Tinsert(t.get(), "end_ms", HOFFSET(EventRecord, end_ms), H5T_NATIVE_INT64);
  H5Tinsert(t.get(), "class", HOFFSET(EventRecord, cls), H5T_NATIVE_UINT8);
  H5Tinsert(t.get(), "link", HOFFSET(EventRecord, link), H5T_NATIVE_INT32);
  H5Tinsert(t.get(), "peak_force_n", HOFFSET(EventRecord, peak_force_n), H5T_NATIVE_DOUBLE);
  H5Tinsert(t.get(), "description", HOFFSET(EventRecord, description), str.get());
  return t;
}
/// "a, b, c"
inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
} // namespace detail

inline TorqueLog read_log(const std::string& path, const LogReadOptions& opt = {}) {
  h5::File f = h5::File::open(path);
  TorqueLog log;
  // The signal's shape first (no values read), then only the rows asked for.
  auto a = h5::read_array<double>(f.id(), opt.signal, path, h5::Rows{0, 0});
  if (!a.dims.empty()) a.dims[0] = a.total_rows; // (a scalar dataset has none: refused below)
  if (a.dims.size() != 2)
    throw Error(path + ": " + opt.signal + " has shape " + h5::dims_str(a.dims) +
                ", expected [samples, joints]");
  const std::size_t whole = a.dims[0], all = a.dims[1];
  if (whole == 0 || all == 0) throw Error(path + ": " + opt.signal + " is empty");
  h5::Handle ds = h5::open_dataset(f.id(), opt.signal, path);

  std::vector<int> ids(all);
  for (std::size_t j = 0; j < all; ++j) ids[j] = int(j);
  std::vector<std::string> names(all);
  for (std::size_t j = 0; j < all; ++j) names[j] = "joint" + std::to_string(j);
  if (h5::has_attr(ds.get(), "joint_ids")) {
    auto v = h5::read_numeric_attrs<std::int64_t>(ds.get(), "joint_ids", path + ": " + opt.signal);
    if (v.size() != all)
      throw Error(path + ": joint_ids has " + std::to_string(v.size()) + " entries for " +
                  std::to_string(all) + " columns");
    for (std::size_t j = 0; j < all; ++j) {
      // Joints are looked up by id (windows, labels by link, --joints): two columns with one id
      // would make every lookup of it silently take the first.
      if (v[j] < 0 || v[j] > 1000000)
        throw Error(path + ": joint id " + std::to_string(v[j]) + " is not in 0..1000000");
      for (std::size_t k = 0; k < j; ++k)
        if (v[k] == v[j])
          throw Error(path + ": joint id " + std::to_string(v[j]) + " appears twice in joint_ids");
      ids[j] = int(v[j]);
    }
  }
  if (h5::has_attr(ds.get(), "joint_names")) {
    names = h5::read_string_attrs(ds.get(), "joint_names", path + ": " + opt.signal);
    if (names.size() != all)
      throw Error(path + ": joint_names has " + std::to_string(names.size()) + " entries for " +
                  std::to_string(all) + " columns");
  }
  log.sample_rate_hz = opt.sample_rate_hz > 0 ? opt.sample_rate_hz : 1000.0;
  if (h5::has_attr(ds.get(), "sample_rate_hz")) {
    auto r = h5::read_numeric_attrs<double>(ds.get(), "sample_rate_hz", path + ": " + opt.signal);
    if (r.size() != 1 || !(r[0] > 0))
      throw Error(path + ": sample_rate_hz must be one positive number");
    log.sample_rate_hz = r[0];
  }

  // The whole log's time, then the rows [r0, r1) of the slice asked for.
  std::vector<std::int64_t> time;
  if (h5::exists(f.id(), "time_ms")) {
    auto t = h5::read_array<std::int64_t>(f.id(), "time_ms", path);
    if (t.dims.size() != 1 || t.dims[0] != whole)
      throw Error(path + ": time_ms has shape " + h5::dims_str(t.dims) + ", expected [" +
                  std::to_string(whole) + "]");
    for (std::size_t i = 1; i < whole; ++i)
      if (t.data[i] <= t.data[i - 1])
        throw Error(path + ": time_ms is not increasing at sample " + std::to_string(i));
    time = std::move(t.data);
  } else {
    time.resize(whole);
    for (std::size_t i = 0; i < whole; ++i)
      time[i] = std::int64_t(std::llround(double(i) * 1000.0 / log.sample_rate_hz));
  }
  std::size_t r0 = 0, r1 = whole;
  if (opt.start_ms)
    r0 = std::size_t(std::lower_bound(time.begin(), time.end(), *opt.start_ms) - time.begin());
  if (opt.end_ms)
    r1 = std::size_t(std::lower_bound(time.begin(), time.end(), *opt.end_ms) - time.begin());
  if (r1 <= r0)
    throw Error(path + ": no sample in [" +
                (opt.start_ms ? std::to_string(*opt.start_ms) : "start") + ", " +
                (opt.end_ms ? std::to_string(*opt.end_ms) : "end") + ") ms (the log runs " +
                std::to_string(time.front()) + ".." + std::to_string(time.back()) + " ms)");
  const h5::Rows rows = r0 == 0 && r1 == whole ? h5::Rows{} : h5::Rows{r0, r1};
  const std::size_t n = r1 - r0;
  a = h5::read_array<double>(f.id(), opt.signal, path, rows);
  log.time_ms.assign(time.begin() + std::ptrdiff_t(r0), time.begin() + std::ptrdiff_t(r1));
  time = {};

  std::vector<int> cols = opt.columns;
  if (cols.empty())
    for (std::size_t j = 0; j < all; ++j) cols.push_back(int(j));
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const int c = cols[k];
    if (c < 0 || std::size_t(c) >= all)
      throw Error(path + ": column " + std::to_string(c) + " out of range (the signal has " +
                  std::to_string(all) + " columns)");
    // One column twice would be one sensor read as two joints (--columns 0 0 1 2 3 4 5).
    if (std::find(cols.begin(), cols.begin() + std::ptrdiff_t(k), c) !=
        cols.begin() + std::ptrdiff_t(k))
      throw Error(path + ": --columns names column " + std::to_string(c) + " twice");
  }
  const std::size_t J = cols.size();
  log.tau.resize(n * J);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < J; ++k) log.tau[i * J + k] = a.data[i * all + std::size_t(cols[k])];
  for (int c : cols)
    log.joint_ids.push_back(ids[std::size_t(c)]), log.joint_names.push_back(names[std::size_t(c)]);

  for (std::size_t k = 0; k < J; ++k) {
    std::optional<double> last;
    std::size_t bad = 0, first_bad = n;
    for (std::size_t i = 0; i < n; ++i) {
      double& v = log.tau[i * J + k];
      if (std::isfinite(v)) {
        last = v;
        continue;
      }
      if (first_bad == n) first_bad = i;
      ++bad;
      if (opt.non_finite == NonFinite::error)
        throw Error(path + ": " + opt.signal + " has a non-finite value at sample " +
                    std::to_string(r0 + i) + ", joint " + std::to_string(log.joint_ids[k]) +
                    " (use the 'hold' policy to replace such values by the last finite one)");
      if (opt.non_finite == NonFinite::keep) continue;
      if (last) v = *last;
    }
    if (opt.non_finite == NonFinite::keep) {
      if (bad == n)
        throw Error(path + ": joint " + std::to_string(log.joint_ids[k]) + " has no finite value");
      continue;
    }
    if (bad && first_bad == 0) { // a leading run: take the first finite value
      std::size_t i = 0;
      while (i < n && !std::isfinite(a.data[i * all + std::size_t(cols[k])])) ++i;
      if (i == n)
        throw Error(path + ": joint " + std::to_string(log.joint_ids[k]) + " has no finite value");
      for (std::size_t m = 0; m < i; ++m) log.tau[m * J + k] = log.tau[i * J + k];
    }
  }

  // The shape a per-sample dataset must have: its rows the signal's (all of them, whatever was
  // read), `per` values each.
  auto check_shape = [&](const auto& arr, const std::string& name, std::size_t rank,
                         const std::string& like) {
    auto d = arr.dims;
    if (!d.empty()) d[0] = arr.total_rows;
    if (d.size() != rank || d[0] != whole || (rank == 2 && d[1] != all))
      throw Error(path + ": " + name + " has shape " + h5::dims_str(d) + ", expected [" +
                  std::to_string(whole) +
                  (rank == 2 ? ", " + std::to_string(all) + "]" + like : "]"));
  };
  if (h5::exists(f.id(), "label")) {
    auto l = h5::read_array<std::int64_t>(f.id(), "label", path, rows);
    check_shape(l, "label", 1, "");
    {
      h5::Handle ds = h5::open_dataset(f.id(), "label", path);
      if (h5::has_attr(ds.get(), "classes")) {
        const auto names = h5::read_string_attrs(ds.get(), "classes", path + ": label");
        log.classes = class_set_of(names);
        if (names != class_names(log.classes))
          throw Error(path + ": label@classes is '" + detail::joined(names) +
                      "'; a log's classes are '" + detail::joined(class_names(ClassSet::three)) +
                      "' or '" + detail::joined(class_names(ClassSet::two)) + "'");
      }
    }
    log.label.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (l.data[i] < 0 || l.data[i] > 3)
        throw Error(path + ": label " + std::to_string(l.data[i]) + " at sample " +
                    std::to_string(r0 + i) + " is not a class id (0-3)");
      if (log.classes == ClassSet::two && (l.data[i] & 1))
        throw Error(path + ": label " + std::to_string(l.data[i]) + " at sample " +
                    std::to_string(r0 + i) +
                    " is a Contact, but the log's classes are No Contact and Collision");
      log.label[i] = std::uint8_t(l.data[i]);
    }
  }
  if (h5::exists(f.id(), "joint_label")) {
    auto l = h5::read_array<std::int64_t>(f.id(), "joint_label", path, rows);
    check_shape(l, "joint_label", 2, " like " + opt.signal);
    log.joint_label.resize(n * J);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < J; ++k) {
        const std::int64_t v = l.data[i * all + std::size_t(cols[k])];
        if (v < 0 || v > 3)
          throw Error(path + ": joint_label " + std::to_string(v) + " at sample " +
                      std::to_string(r0 + i) + " is not a class id (0-3)");
        log.joint_label[i * J + k] = std::uint8_t(v);
      }
  }
  // Optional joint state, the same columns as the torques.
  for (auto [name, out] : {std::pair{"q", &log.q}, std::pair{"qd", &log.qd}}) {
    if (!opt.joint_state || !h5::exists(f.id(), name)) continue;
    auto s = h5::read_array<double>(f.id(), name, path, rows);
    check_shape(s, name, 2, " like " + opt.signal);
    out->resize(n * J);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < J; ++k) {
        const double v = s.data[i * all + std::size_t(cols[k])];
        if (!std::isfinite(v))
          throw Error(path + ": " + name + " has a non-finite value at sample " +
                      std::to_string(r0 + i));
        (*out)[i * J + k] = v;
      }
  }
  if (h5::exists(f.id(), "events")) {
    h5::Handle ev = h5::open_dataset(f.id(), "events", path);
    h5::Handle space(H5Dget_space(ev.get()), H5Sclose);
    const hssize_t m = H5Sget_simple_extent_npoints(space.get());
    {
      h5::Handle file_type(H5Dget_type(ev.get()), H5Tclose);
      h5::check_claim(ev.get(), static_cast<long double>(m), sizeof(detail::EventRecord),
                      H5Tget_size(file_type.get()),
                      path + ": events claims " + std::to_string(m) + " rows");
    }
    std::vector<detail::EventRecord> rec(std::size_t(std::max<hssize_t>(m, 0)));
    h5::Handle type = detail::event_type();
    if (!rec.empty()) {
      h5::detail::check(H5Dread(ev.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data()),
                        path + ": cannot read events (wrong fields?)");
      for (const auto& r : rec)
        log.events.push_back({r.start_ms, r.end_ms, r.cls, r.link, r.peak_force_n,
                              r.description ? r.description : ""});
      H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, rec.data());
    }
  }
  return log;
}

inline void write_log(const std::string& path, const TorqueLog& log) {
  const std::size_t n = log.samples(), J = log.joints();
  if (log.tau.size() != n * J) throw Error(path + ": tau_ext size does not match samples x joints");
  if (log.joint_names.size() != J) throw Error(path + ": one joint name per joint needed");
  if (!log.label.empty() && log.label.size() != n)
    throw Error(path + ": one label per sample needed");
  if (log.classes == ClassSet::two)
    for (std::size_t i = 0; i < log.label.size(); ++i)
      if (log.label[i] & 1)
        throw Error(path + ": label " + std::to_string(log.label[i]) + " at sample " +
                    std::to_string(i) + " is a Contact in a log of two classes");
  if ((!log.q.empty() && log.q.size() != n * J) || (!log.qd.empty() && log.qd.size() != n * J))
    throw Error(path + ": q and qd must be samples x joints like tau_ext");
  if (!log.joint_label.empty() && log.joint_label.size() != n * J)
    throw Error(path + ": joint_label must be samples x joints like tau_ext");
  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    h5::write_array<double>(f.id(), "tau_ext", {n, J}, log.tau.data(), path);
    {
      h5::Handle ds(H5Dopen2(f.id(), "tau_ext", H5P_DEFAULT), H5Dclose);
      h5::write_numeric_attrs<double>(ds.get(), "sample_rate_hz", {log.sample_rate_hz}, true, path);
      h5::write_string_attrs(ds.get(), "joint_names", log.joint_names, false, path);
      std::vector<std::int64_t> ids(log.joint_ids.begin(), log.joint_ids.end());
      h5::write_numeric_attrs<std::int64_t>(ds.get(), "joint_ids", ids, false, path);
      h5::write_string_attr(ds.get(), "unit", "Nm", path);
    }
    h5::write_array<std::int64_t>(f.id(), "time_ms", {n}, log.time_ms.data(), path);
    if (!log.label.empty()) {
      h5::write_array<std::uint8_t>(f.id(), "label", {n}, log.label.data(), path);
      if (log.classes == ClassSet::two) {
        h5::Handle ds(H5Dopen2(f.id(), "label", H5P_DEFAULT), H5Dclose);
        h5::write_string_attrs(ds.get(), "classes", class_names(log.classes), false, path);
      }
    }
    if (!log.joint_label.empty())
      h5::write_array<std::uint8_t>(f.id(), "joint_label", {n, J}, log.joint_label.data(), path);
    if (!log.q.empty()) h5::write_array<double>(f.id(), "q", {n, J}, log.q.data(), path);
    if (!log.qd.empty()) h5::write_array<double>(f.id(), "qd", {n, J}, log.qd.data(), path);
    if (!log.events.empty()) {
      std::vector<detail::EventRecord> rec;
      for (const auto& e : log.events)
        rec.push_back({e.start_ms, e.end_ms, e.cls, e.link, e.peak_force_n,
                       const_cast<char*>(e.description.c_str())});
      const hsize_t m = rec.size();
      h5::Handle space(H5Screate_simple(1, &m, nullptr), H5Sclose);
      h5::Handle type = detail::event_type();
      h5::Handle ds = h5::detail::check(H5Dcreate2(f.id(), "events", type.get(), space.get(),
                                                   H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                        H5Dclose, path + ": cannot create events");
      h5::detail::check(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rec.data()),
                        path + ": cannot write events");
    }
    f.close();
  });
}

} // namespace cacc::io
