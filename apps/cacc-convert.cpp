// cacc-convert: a lab's own log (CSV, MATLAB .mat; or a cacc log at another rate) into cacc's
// torque log (docs/log-format.md),
// its timing repaired and, with --resample-hz, resampled (libsoxr).
//   cacc-convert --input X.csv --out LOG.h5 [--time-column NAME] [--columns NAME ...]
//                [--label-column NAME | --events EVENTS.csv] [--resample-hz HZ]
#include "cacc/convert/to_log.hpp"
#include "cacc/io/atomic.hpp"
#include "common/flags.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>

using namespace cacc;

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string hz(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g Hz", v);
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-convert: a lab's own torque log (CSV with a header row, or a MATLAB .mat "
               "file) into cacc's log format, stamps on a regular grid, optionally resampled"};
  app.footer("Example:\n  cacc-convert --input franka.csv --time-column time --columns "
             "tau_ext_hat_filtered --events events.csv --resample-hz 1000 --out franka.h5");
  std::string input, out, events, unit = "auto", format = "auto";
  convert::ConvertOptions o;
  app.add_option("--input", input,
                 "the log: .csv (`,` `;` tab or white space), .mat (v5, v7.3) or a cacc log (.h5) "
                 "to resample")
      ->required();
  app.add_option("--out", out, "the torque log to write (HDF5)")->required();
  app.add_option("--format", format, "input format (default: from the file name)")
      ->check(CLI::IsMember({"auto", "csv", "mat", "h5"}))
      ->capture_default_str();
  app.add_option(
      "--time-column", o.time_column,
      "time column (default: one called time, t, timestamp, time_s, time_ms, time_us or time_ns)");
  app.add_option("--time-unit", unit,
                 "unit of the time column (auto: a name ending in _us, _ns, ms or _s, else "
                 "seconds when the median step is below 0.5, else ms unless that would be "
                 "below 10 Hz)")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}))
      ->capture_default_str();
  app.add_option("--columns", o.columns,
                 "torque columns by name or pattern ('tau_ext_*'; a MATLAB matrix's name: all its "
                 "columns; default: all but time and columns named label, collision, contact or "
                 "class)");
  auto* label = app.add_option("--label-column", o.label_column,
                               "per-row label: class 0-3 (0 No Contact, 1 Contact, 2 Collision), "
                               "or values --label-map names");
  std::vector<std::string> label_map;
  std::string classes;
  app.add_option("--label-map", label_map,
                 "VALUE=CLASS, class no_contact, contact or collision: each replaces the "
                 "default's (0=no_contact,1=contact,2=collision), and a class no value maps to is "
                 "left out: 1=collision makes a two-class log (No Contact, Collision)");
  app.add_option("--classes", classes,
                 "the log's class set: three (No Contact, Contact, Collision) or two (No Contact, "
                 "Collision); default: as --label-map leaves it")
      ->check(CLI::IsMember({"two", "three"}));
  app.add_option("--events", events, "events CSV: start_ms,end_ms,class (or start_s,end_s)")
      ->excludes(label);
  app.add_option("--rate-hz", o.rate_hz,
                 "the sample rate (needed without a time column; default: from the median step)")
      ->check(apps::positive_real());
  app.add_option("--resample-hz", o.resample_hz, "resample to this rate (at most 1000)")
      ->check(apps::real_range(1, 1000));
  app.add_option("--fill-gaps-ms", o.fill_gaps_ms,
                 "interpolate gaps up to this long; longer ones stay gaps")
      ->check(apps::real_range(0, 1e6))
      ->capture_default_str();
  app.add_option("--joint-ids", o.joint_ids, "the robot's ids of the torque columns (default 0..)");
  app.add_flag("--time-repair", o.time_repair,
               "stamps that go back or repeat are put on the next grid point (every row is a "
               "sample; the clock failed) instead of refused or dropped; the report says how many");
  convert::CsvOptions csv;
  bool no_header = false;
  app.add_flag("--no-header", no_header,
               "a CSV without a header row: columns are named by their numbers from 1 (as cut "
               "and awk count), e.g. --time-column 1 --columns 2 3 4 --label-column 8");
  apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    io::check_writable(out);
    io::check_not_input(out, "--out", {input});
    if (!std::filesystem::is_regular_file(input)) throw Error(input + ": no such file");
    o.time_unit = unit == "s"    ? convert::TimeUnit::seconds
                  : unit == "ms" ? convert::TimeUnit::milliseconds
                  : unit == "us" ? convert::TimeUnit::microseconds
                  : unit == "ns" ? convert::TimeUnit::nanoseconds
                                 : convert::TimeUnit::automatic;
    if (format == "auto") {
      const auto ext = std::filesystem::path(input).extension().string();
      if (ext == ".mat" || ext == ".MAT")
        format = "mat";
      else if (ext == ".csv" || ext == ".CSV" || ext == ".txt" || ext == ".tsv")
        format = "csv";
      else if (ext == ".h5" || ext == ".hdf5")
        format = "h5";
      else
        throw Error(input + ": not .csv, .mat or .h5; say which with --format csv|mat|h5");
    }
    if (!label_map.empty() || !classes.empty()) convert::parse_label_map(o, label_map, classes);
    if (!events.empty()) o.events = convert::read_events(events);
    convert::Table table;
    io::TorqueLog own; // a cacc log: its ids, labels and events go along
    if (format == "h5") {
      own = io::read_log(input);
      table = convert::table_of(own);
      if (o.joint_ids.empty() && o.columns.empty()) o.joint_ids = own.joint_ids;
      if (o.label_column.empty() && o.events.empty() && !own.label.empty())
        o.label_column = "label";
      if (label_map.empty() && classes.empty() && own.classes == ClassSet::two)
        o.classes = ClassSet::two; // a two-class log stays one
    } else {
      csv.header = !no_header;
      if (no_header && format == "mat")
        throw Error("--no-header is for CSV input; " + input + " is .mat");
      table = format == "mat" ? convert::read_mat(input) : convert::read_csv(input, csv);
    }
    convert::ConvertReport r;
    io::TorqueLog log = convert::to_log(table, o, input, &r);
    if (format == "h5" && events.empty()) log.events = own.events;

    std::cout << "read " << input << ": " << r.rows << " rows; time " << r.time_column
              << (r.time_unit.empty() ? "" : " (" + r.time_unit + ")") << "; "
              << r.torque_columns.size() << " torque columns (" << r.torque_columns.front()
              << (r.torque_columns.size() > 1 ? " .. " + r.torque_columns.back() : "") << ")\n";
    std::cout << "timing: " << hz(r.rate_hz) << ", jitter up to " << fixed(r.max_jitter_ms, 3)
              << " ms put on the grid, " << r.duplicates << " duplicated stamps dropped, "
              << (o.time_repair ? std::to_string(r.repaired) + " stamps repaired, " : "")
              << r.gaps_filled << " gaps filled (" << r.samples_filled << " samples), "
              << r.gaps_kept << " gaps kept";
    if (r.gaps_kept) std::cout << " (longest " << fixed(r.longest_gap_kept_ms, 1) << " ms)";
    std::cout << "\n";
    if (r.out_rate_hz != r.rate_hz)
      std::cout << "resampled " << hz(r.rate_hz) << " -> " << hz(r.out_rate_hz)
                << " (libsoxr, very high quality)\n";
    if (r.events_outside)
      std::cerr << "cacc-convert: warning: " << r.events_outside << " of " << r.events
                << " --events rows fall outside the log's time (" << log.time_ms.front() << " to "
                << log.time_ms.back() << " ms): "
                << (r.events_outside == r.events ? "no sample is labelled by them"
                                                 : "they label nothing")
                << " (are their times in the log's clock and unit?)\n";
    if (r.non_finite)
      std::cout << "warning: " << r.non_finite
                << " NaN or infinite torques kept (the apps refuse them unless --hold-nan)\n";
    io::write_log(out, log);
    std::cout << "wrote " << out << ": " << log.samples() << " samples, " << log.joints()
              << " joints, " << hz(log.sample_rate_hz) << ", " << log.time_ms.front() << " to "
              << log.time_ms.back() << " ms";
    if (!log.label.empty()) {
      std::size_t c[4] = {};
      for (auto l : log.label) ++c[l & 3];
      std::cout << "; labels No Contact " << c[0];
      if (log.classes != ClassSet::two) std::cout << ", Contact " << c[1];
      std::cout << ", Collision " << c[2] + c[3]
                << (log.classes == ClassSet::two ? " (two classes)" : "");
    }
    std::cout << "\n";
  } catch (const std::bad_alloc&) { // (a resampling ratio or a file beyond this machine)
    std::cerr << "cacc-convert: error: " << input << ": out of memory converting it\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cacc-convert: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
