// Foreign logs into torque logs (cacc/convert): CSV and MATLAB tables, the timing repairs on
// hand-made stamps with answers worked out by hand, labels from a column and from events, and
// the resampler against signals with known answers (a sine at another rate; a tone above the new
// Nyquist frequency, which band-limited resampling removes and decimation would alias).
#define BOOST_TEST_MODULE convert
#include "cacc/convert/to_log.hpp"
#include "cacc/data/windows.hpp"
#include "common/files.hpp"
#include "error_of.hpp"
#include "memory_cap.hpp"

#include <boost/test/unit_test.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <vector>

using namespace cacc;
using test::error_of;

namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

convert::Table table(std::vector<std::string> names, std::vector<std::vector<double>> cols) {
  convert::Table t;
  t.names = std::move(names);
  t.columns = std::move(cols);
  return t;
}

/// RMS of a over [from, to) and the largest |a - b| there.
double rms(const std::vector<double>& a, std::size_t from, std::size_t to) {
  double s = 0;
  for (std::size_t i = from; i < to; ++i) s += a[i] * a[i];
  return std::sqrt(s / double(to - from));
}

} // namespace

BOOST_AUTO_TEST_CASE(csv_with_any_separator_and_time_in_seconds) {
  test::TempDir dir;
  for (const char* sep : {",", ";", "\t"}) {
    std::string text = std::string("time_s") + sep + "\"tau 1\"" + sep + "tau_2\r\n";
    for (int i = 0; i < 5; ++i)
      text += std::to_string(0.5 + 0.002 * i) + sep + std::to_string(i) + sep +
              (i == 3 ? std::string("nan") : std::to_string(-2.5 * i)) + "\r\n";
    dir.write("a.csv", text + "\n");
    const auto t = convert::read_csv(dir / "a.csv");
    BOOST_TEST(t.names == (std::vector<std::string>{"time_s", "tau 1", "tau_2"}),
               boost::test_tools::per_element());
    BOOST_TEST(t.rows() == 5u);
    BOOST_TEST(t.lines.front() == 2u);
    BOOST_TEST(std::isnan(t.columns[2][3]));
    convert::ConvertReport r;
    const auto log = convert::to_log(t, {}, "a.csv", &r);
    BOOST_TEST(r.time_column == "time_s");
    BOOST_TEST(r.time_unit == "s");
    BOOST_TEST(log.sample_rate_hz == 500.0);
    BOOST_TEST(log.time_ms == (std::vector<std::int64_t>{500, 502, 504, 506, 508}),
               boost::test_tools::per_element());
    BOOST_TEST(log.joints() == 2u);
    BOOST_TEST(log.joint_names[0] == "tau 1");
    BOOST_TEST(log.at(4, 0) == 4.0);
    BOOST_TEST(log.at(2, 1) == -5.0);
    BOOST_TEST(r.non_finite == 1u);
    BOOST_TEST(log.label.empty());
  }
}

// Real robots' CSVs (issue 46): white space between the fields, no header row (columns by number
// from 1, as cut and awk count), torque columns by pattern, and a label-like column never taken
// for a joint.
BOOST_AUTO_TEST_CASE(real_csvs_without_header_white_space_and_patterns) {
  test::TempDir dir;
  dir.write("ws.csv", "  t   j1\tj2  collision\r\n0.00 1.5 -2 0\n0.01  2.5 -3 1\n0.02 3.5 -4 1\n");
  auto t = convert::read_csv(dir / "ws.csv");
  BOOST_TEST(t.names == (std::vector<std::string>{"t", "j1", "j2", "collision"}),
             boost::test_tools::per_element());
  BOOST_TEST(t.columns[1][1] == 2.5);
  convert::ConvertReport r;
  auto log = convert::to_log(t, {}, "ws.csv", &r);
  BOOST_TEST(r.torque_columns == (std::vector<std::string>{"j1", "j2"}),
             boost::test_tools::per_element()); // "collision" is not a joint
  BOOST_TEST(log.sample_rate_hz == 100.0);
  BOOST_TEST(log.label.empty()); // (named as the labels only when asked: --label-column)

  dir.write("bare.csv", "0 1.5 -2 0\n10 2.5 -3 2\n20 3.5 -4 2\n30 4.5 -5 0\n");
  BOOST_TEST(error_of([&] { (void)convert::read_csv(dir / "bare.csv"); })
                 .find("the first row is numbers; a header row of column names is needed (or "
                       "--no-header") != std::string::npos);
  t = convert::read_csv(dir / "bare.csv", {.header = false});
  BOOST_TEST(t.names == (std::vector<std::string>{"1", "2", "3", "4"}),
             boost::test_tools::per_element());
  BOOST_TEST(t.rows() == 4u); // the first line is data
  BOOST_TEST(t.lines.front() == 1u);
  convert::ConvertOptions o;
  o.time_column = "1", o.columns = {"3", "2"}, o.label_column = "4";
  log = convert::to_log(t, o, "bare.csv");
  BOOST_TEST(log.time_ms == (std::vector<std::int64_t>{0, 10, 20, 30}),
             boost::test_tools::per_element());
  BOOST_TEST(log.joints() == 2u);
  BOOST_TEST(log.at(1, 0) == -3.0); // column 3 first, as asked
  BOOST_TEST(log.at(1, 1) == 2.5);
  BOOST_TEST(log.label == (std::vector<std::uint8_t>{0, 2, 2, 0}),
             boost::test_tools::per_element());
  dir.write("short.csv", "0 1 2\n10 1\n");
  BOOST_TEST(error_of([&] { (void)convert::read_csv(dir / "short.csv", {.header = false}); }) ==
             (dir / "short.csv") + " line 2: 2 fields, the first row has 3");

  dir.write("glob.csv", "time_ms,tau_ext_1,q_1,tau_ext_2,label\n0,1,9,2,0\n1,3,9,4,0\n");
  t = convert::read_csv(dir / "glob.csv");
  o = {};
  o.columns = {"tau_ext_*"};
  convert::ConvertReport g;
  (void)convert::to_log(t, o, "glob.csv", &g);
  BOOST_TEST(g.torque_columns == (std::vector<std::string>{"tau_ext_1", "tau_ext_2"}),
             boost::test_tools::per_element());
  o.columns = {"force_*"};
  BOOST_TEST(error_of([&] {
               (void)convert::to_log(t, o, "glob.csv");
             }).find("no column 'force_*' for --columns") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(csv_refusals_name_the_file_line_and_column) {
  test::TempDir dir;
  const auto err = [&](const std::string& text) {
    dir.write("b.csv", text);
    return error_of([&] { (void)convert::read_csv(dir / "b.csv"); });
  };
  BOOST_TEST(contains(err("t,a\n1,2\n2,x3\n"), "b.csv line 3, column 'a': 'x3' is not a number"));
  BOOST_TEST(contains(err("t,a\n1,2\n2,3,4\n"), "b.csv line 3: 3 fields, the header has 2"));
  BOOST_TEST(contains(err("t,a,a\n1,2,3\n"), "the column name 'a' appears twice"));
  BOOST_TEST(contains(err("1,2\n3,4\n"), "a header row of column names is needed"));
  BOOST_TEST(contains(err("t,a\n"), "a header but no rows"));
  BOOST_TEST(contains(err("\n\n"), "empty file"));
  // A spreadsheet's UTF-8 byte order mark is not part of the first name; UTF-16 is refused.
  dir.write("bom.csv", "\xEF\xBB\xBFtime_ms;tau\n0;1\n1;2\n");
  BOOST_TEST(convert::read_csv(dir / "bom.csv").names ==
                 (std::vector<std::string>{"time_ms", "tau"}),
             boost::test_tools::per_element());
  BOOST_TEST(contains(err(std::string("\xFF\xFEt\0,\0a\0\n\0", 10)),
                      "b.csv: a UTF-16 text file; save it as UTF-8"));
  BOOST_TEST(contains(error_of([&] { (void)convert::read_csv(dir / "none.csv"); }),
                      "none.csv: cannot open"));
  const auto t = table({"t", "a"}, {{0, 1, 2, 0.2, 4}, {1, 2, 3, 4, 5}});
  BOOST_TEST(contains(error_of([&] { (void)convert::to_log(t, {}, "x.csv"); }),
                      "x.csv row 4: the time goes back (from 2.000000 to 0.200000 ms;"));
  convert::ConvertOptions o;
  o.columns = {"b"};
  BOOST_TEST(contains(error_of([&] { (void)convert::to_log(t, o, "x.csv"); }),
                      "x.csv: no column 'b' for --columns (columns: t, a)"));
  const auto no_time = table({"a"}, {{1, 2, 3}});
  BOOST_TEST(
      contains(error_of([&] { (void)convert::to_log(no_time, {}, "y.csv"); }), "no time column"));
  o = {};
  o.label_column = "a";
  const auto bad_label = table({"t", "a", "b"}, {{0, 1, 2}, {0, 5, 1}, {0, 0, 0}});
  BOOST_TEST(contains(error_of([&] { (void)convert::to_log(bad_label, o, "z.csv"); }),
                      "z.csv row 2, column 'a': label 5 is not a label value (0, 1, 2, 3; "
                      "--label-map gives others)"));
  o = {};
  const auto fast = table({"t", "a"}, {{0, 0.5, 1, 1.5, 2}, {1, 2, 3, 4, 5}});
  BOOST_TEST(
      contains(error_of([&] { (void)convert::to_log(fast, o, "f.csv"); }), "at most 1000 Hz"));
  o.resample_hz = 1000;
  BOOST_TEST(convert::to_log(fast, o, "f.csv").samples() == 3u); // 2.5 ms at 1 kHz, rounded
}

BOOST_AUTO_TEST_CASE(duplicates_jitter_and_gaps_worked_out_by_hand) {
  // 1 kHz (the mean of the ordinary steps), origin 0:
  //   0, 1, 2, 2 (a duplicate), 3.3 (jitter 0.3 -> 3), 3.9 (-> 4), 4.2 (lands on 4 again:
  //   dropped), 5, then 8 (6 and 7 missing: filled), 9, then 30 (20 missing > 10 ms: kept as a
  //   gap), 31.
  const std::vector<double> t{0, 1, 2, 2, 3.3, 3.9, 4.2, 5, 8, 9, 30, 31};
  std::vector<double> a(t.size()), lab(t.size(), 0);
  for (std::size_t i = 0; i < t.size(); ++i) a[i] = 10.0 * double(i);
  lab[8] = 2;
  convert::ConvertOptions o;
  o.label_column = "label";
  convert::ConvertReport r;
  const auto log = convert::to_log(table({"time_ms", "a", "label"}, {t, a, lab}), o, "h.csv", &r);
  BOOST_TEST(r.rate_hz == 1000.0);
  BOOST_TEST(r.duplicates == 2u);
  BOOST_TEST(r.max_jitter_ms == 0.3, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(r.gaps_filled == 1u);
  BOOST_TEST(r.samples_filled == 2u);
  BOOST_TEST(r.gaps_kept == 1u);
  BOOST_TEST(r.longest_gap_kept_ms == 20.0, boost::test_tools::tolerance(1e-9));
  const std::vector<std::int64_t> want_t{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 30, 31};
  BOOST_TEST(log.time_ms == want_t, boost::test_tools::per_element());
  // rows kept: 0, 1, 2, 4, 5, 7, (fill), 8, 9, 10, 11: values 10 x row; 6 and 7 between 70 and 80
  const std::vector<double> want_a{0,  10, 20,  40, 50, 70, 70 + 10.0 / 3, 70 + 20.0 / 3,
                                   80, 90, 100, 110};
  BOOST_REQUIRE(log.tau.size() == want_a.size());
  for (std::size_t i = 0; i < want_a.size(); ++i)
    BOOST_TEST(log.tau[i] == want_a[i], boost::test_tools::tolerance(1e-9));
  const std::vector<std::uint8_t> want_l{0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0};
  BOOST_TEST(log.label == want_l, boost::test_tools::per_element());
  // the gap is a gap: no window spans it
  BOOST_TEST(contains(error_of([&] {
                        std::vector<double> w(100);
                        data::window_at(log, 0, 20, {.length = 12, .lead = 0}, w);
                      }),
                      "without gaps"));
}

// --time-repair: a clock that froze (the same stamp three times) and one that went back (to 2 ms
// after 6) - by hand: every row is a sample, put on the next grid point after the row before.
BOOST_AUTO_TEST_CASE(time_repair_puts_stamps_that_go_back_or_repeat_on_the_grid) {
  // 1 kHz: 0, 1, 2, 2, 2 (frozen: -> 3, 4), 5, 6, 2 (back: -> 7), 8, 9.
  const std::vector<double> t{0, 1, 2, 2, 2, 5, 6, 2, 8, 9};
  std::vector<double> a(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) a[i] = double(i);
  const auto tab = table({"time_ms", "a"}, {t, a});
  convert::ConvertOptions o;
  o.rate_hz = 1000; // (the frozen clock's steps say nothing of the rate)
  BOOST_TEST(contains(error_of([&] { (void)convert::to_log(tab, o, "r.csv"); }),
                      "the time goes back (from 6.000000 to 2.000000 ms; --time-repair puts"));
  o.time_repair = true;
  convert::ConvertReport r;
  const auto log = convert::to_log(tab, o, "r.csv", &r);
  BOOST_TEST(r.repaired == 3u);
  BOOST_TEST(r.duplicates == 0u);
  BOOST_TEST(log.time_ms == (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}),
             boost::test_tools::per_element());
  BOOST_TEST(log.tau == a, boost::test_tools::per_element()); // every row kept, in order
}

BOOST_AUTO_TEST_CASE(labels_from_an_events_file) {
  test::TempDir dir;
  dir.write("ev.csv", "start_s;end_s;class;note\n0.010;0.020;1;7\n0.015;0.017;2;8\n");
  const auto ev = convert::read_events(dir / "ev.csv");
  BOOST_TEST(ev.size() == 2u);
  BOOST_TEST(ev[1].start_ms == 15);
  BOOST_TEST(ev[1].end_ms == 17);
  std::vector<double> t(30), a(30, 1.0);
  for (std::size_t i = 0; i < 30; ++i) t[i] = double(i);
  convert::ConvertOptions o;
  o.events = ev;
  const auto log = convert::to_log(table({"t", "a"}, {t, a}), o, "e.csv");
  for (std::size_t i = 0; i < 30; ++i) {
    const std::uint8_t want = i >= 15 && i < 17 ? 2 : (i >= 10 && i < 20 ? 1 : 0);
    BOOST_TEST(log.label[i] == want, "sample " << i);
  }
  BOOST_TEST(log.events.size() == 2u);
  dir.write("bad.csv", "start_ms,end_ms,class\n5,4,1\n");
  BOOST_TEST(contains(error_of([&] { (void)convert::read_events(dir / "bad.csv"); }),
                      "bad.csv line 2: an event needs a start before its end"));
  dir.write("bad.csv", "start_ms,end_ms,class\n4,5,7\n");
  BOOST_TEST(contains(error_of([&] { (void)convert::read_events(dir / "bad.csv"); }),
                      "is not 1 (Contact), 2 (Collision) or 3"));
  dir.write("bad.csv", "onset,end,class\n4,5,1\n");
  BOOST_TEST(contains(error_of([&] { (void)convert::read_events(dir / "bad.csv"); }),
                      "needs the columns start_ms, end_ms"));
}

BOOST_AUTO_TEST_CASE(a_matlab_v5_file_written_by_scipy) {
  // tests/reference/make_mat_fixture.py: t (s, 500 Hz from 0.1 s), tau N x 7, label, a struct
  // data.tau_ext of 7 x N (channels x samples) = -tau, and a string (skipped).
  const auto t = convert::read_mat(test::fixture("log_scipy.mat"));
  BOOST_TEST(t.rows() == 600u);
  BOOST_TEST(t.find("note") == -1);
  BOOST_TEST(t.select("tau").size() == 7u);
  BOOST_TEST(t.select("data.tau_ext").size() == 7u);
  for (std::size_t j = 0; j < 7; ++j)
    for (std::size_t i : {0u, 1u, 299u, 599u}) {
      const double want = std::sin(0.01 * double(i) * double(j + 1)) + double(j);
      BOOST_TEST(t.columns[std::size_t(t.find("tau[" + std::to_string(j) + "]"))][i] == want,
                 boost::test_tools::tolerance(1e-12));
      BOOST_TEST(t.columns[std::size_t(t.find("data.tau_ext[" + std::to_string(j) + "]"))][i] ==
                     -want,
                 boost::test_tools::tolerance(1e-6));
    }
  convert::ConvertOptions o;
  o.columns = {"tau"};
  o.label_column = "label";
  o.joint_ids = {11, 12, 13, 14, 15, 16, 17};
  const auto log = convert::to_log(t, o, "log_scipy.mat");
  BOOST_TEST(log.sample_rate_hz == 500.0);
  BOOST_TEST(log.time_ms.front() == 100);
  BOOST_TEST(log.time_ms.back() == 100 + 2 * 599);
  BOOST_TEST(log.joint_ids[3] == 14);
  BOOST_TEST(log.label[150] == 1);
  BOOST_TEST(log.label[305] == 2);
  BOOST_TEST(log.label[400] == 0);
  BOOST_TEST(contains(error_of([] { (void)convert::read_mat(test::fixture("thesis_net.io.h5")); }),
                      "not a MATLAB .mat file"));
}

BOOST_AUTO_TEST_CASE(a_matlab_v73_file_round_trips) {
  test::TempDir dir;
  const std::string path = dir / "v73.mat";
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT73);
  BOOST_REQUIRE_MESSAGE(mat, "matio cannot write v7.3 files (built without HDF5?)");
  std::vector<double> tau(3 * 50);
  for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = double(i);
  std::size_t dims[2] = {50, 3};
  matvar_t* v = Mat_VarCreate("tau", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, tau.data(), 0);
  BOOST_REQUIRE(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(v);
  Mat_Close(mat);
  const auto t = convert::read_mat(path);
  BOOST_TEST(t.rows() == 50u);
  BOOST_TEST(t.names.size() == 3u);
  BOOST_TEST(t.columns[2][7] == 107.0); // column-major: element (7, 2)
}

// A variable whose header claims more values than the file holds: matio would allocate what the
// header says before reading (the fuzz target's finding: a 14 TB malloc); refused first.
BOOST_AUTO_TEST_CASE(a_matlab_header_claiming_too_much_is_refused) {
  test::TempDir dir;
  const std::string path = dir / "v5.mat";
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  BOOST_REQUIRE(mat);
  std::vector<double> tau(3 * 50, 1.0);
  std::size_t dims[2] = {50, 3};
  matvar_t* v = Mat_VarCreate("tau", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, tau.data(), 0);
  BOOST_REQUIRE(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) == 0);
  Mat_VarFree(v);
  Mat_Close(mat);
  BOOST_TEST(convert::read_mat(path).rows() == 50u);
  // The dimensions subelement: miINT32 (5), 8 bytes, then 50 and 3; 50 becomes 2^31 - 1.
  std::string bytes = test::read_text(path);
  const std::string want("\x05\0\0\0\x08\0\0\0\x32\0\0\0\x03\0\0\0", 16);
  const auto at = bytes.find(want);
  BOOST_REQUIRE(at != std::string::npos);
  bytes.replace(at + 8, 4, std::string("\xff\xff\xff\x7f", 4));
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  BOOST_TEST(error_of([&] { (void)convert::read_mat(path); }) ==
             path +
                 ": variable tau claims 6442450941 values, more than the file can hold (corrupt?)");
}

// libsoxr writes through a null pointer when its allocations fail (ulimit -v: a segfault in
// cacc-convert); resample makes sure of the memory first and refuses in one line. Run in a child
// whose address space is capped just above what it uses (not under the sanitizers: their shadow
// memory does not fit any cap).
BOOST_AUTO_TEST_CASE(resampling_short_of_memory_is_refused_not_a_crash) {
#ifdef CACC_SANITIZED
  BOOST_TEST_MESSAGE("skipped under the sanitizers");
#else
  std::vector<double> in(2 * 20000, 0.5);
  // room for the output (3.2 MB), not for soxr's buffers besides it
  const int status = test::wait_status_under_cap(5u << 20, [&] {
    try {
      (void)convert::resample(in, 2, 100, 1000); // 20 000 frames to 200 000: 3.5 MB and more
      return 2;
    } catch (const Error& e) {
      return std::string(e.what()).find("not enough memory to resample 20000 samples to "
                                        "200000") == 0
                 ? 0
                 : 3;
    } catch (...) {
      return 4;
    }
  });
  BOOST_TEST(WIFEXITED(status), "the child died of signal " << WTERMSIG(status));
  BOOST_TEST(WEXITSTATUS(status) == 0); // 2: resampled anyway, 3: another message, 4: not Error
#endif
}

BOOST_AUTO_TEST_CASE(resampling_a_sine_gives_the_sine_at_the_new_rate) {
  // 7 Hz at 500 Hz -> 1000 Hz: away from the ends, the sine sampled at 1000 Hz.
  const double f = 7, pi = std::numbers::pi;
  std::vector<double> in(1000);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = std::sin(2 * pi * f * double(i) / 500.0);
  const auto out = convert::resample(in, 1, 500, 1000);
  BOOST_REQUIRE(out.size() == 2000u);
  double worst = 0;
  for (std::size_t i = 200; i < 1800; ++i)
    worst = std::max(worst, std::abs(out[i] - std::sin(2 * pi * f * double(i) / 1000.0)));
  BOOST_TEST(worst < 1e-3);
  // two channels interleaved stay apart
  std::vector<double> two(2 * 400);
  for (std::size_t i = 0; i < 400; ++i) two[2 * i] = 1.0, two[2 * i + 1] = -3.0;
  const auto o2 = convert::resample(two, 2, 1000, 500);
  BOOST_REQUIRE(o2.size() == 400u);
  BOOST_TEST(o2[200] == 1.0, boost::test_tools::tolerance(1e-3));
  BOOST_TEST(o2[201] == -3.0, boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(resampling_removes_what_the_new_rate_cannot_hold) {
  // 400 Hz at 1000 Hz -> 500 Hz (Nyquist 250 Hz): taking every other sample would alias it to
  // 100 Hz at full amplitude; the band-limited resampler must remove it (below -60 dB), and keep
  // a 20 Hz tone beside it.
  const double pi = std::numbers::pi;
  std::vector<double> hi(4000), lo(4000);
  for (std::size_t i = 0; i < hi.size(); ++i) {
    hi[i] = std::sin(2 * pi * 400 * double(i) / 1000.0);
    lo[i] = std::sin(2 * pi * 20 * double(i) / 1000.0);
  }
  std::vector<double> decimated;
  for (std::size_t i = 0; i < hi.size(); i += 2) decimated.push_back(hi[i]);
  BOOST_TEST(rms(decimated, 200, 1800) > 0.5); // the alias a naive converter would keep
  const auto a = convert::resample(hi, 1, 1000, 500);
  BOOST_TEST(rms(a, 200, 1800) < 1e-3);
  const auto b = convert::resample(lo, 1, 1000, 500);
  BOOST_TEST(rms(b, 200, 1800) == std::sqrt(0.5), boost::test_tools::tolerance(1e-3));
}

BOOST_AUTO_TEST_CASE(a_log_at_another_rate_is_refused_naming_both_rates) {
  io::TorqueLog log;
  log.sample_rate_hz = 500;
  const auto e = error_of([&] { data::check_rate(log, "ur5.h5"); });
  BOOST_TEST(contains(e, "ur5.h5: sampled at 500 Hz, but cacc's windows and models are 100 "
                         "samples at 1000 Hz"));
  BOOST_TEST(contains(e, "cacc-convert --input ur5.h5 --resample-hz 1000"));
  log.sample_rate_hz = 1000;
  BOOST_TEST(error_of([&] { data::check_rate(log, "ok.h5"); }).empty());
}

// Stamps in microseconds or nanoseconds: said by the column's name or --time-unit; a step that
// read as ms would be below 10 Hz is refused instead of becoming a 1 Hz log (and, resampled to
// 1 kHz, a runaway upsample: nanosecond stamps gave std::bad_alloc).
BOOST_AUTO_TEST_CASE(time_units_and_the_slowest_rate) {
  std::vector<double> us, ns, tau;
  for (int i = 0; i < 50; ++i)
    us.push_back(1e6 + 1000.0 * i), ns.push_back(5e12 + 2e6 * i), tau.push_back(std::sin(i));
  convert::ConvertOptions o;
  const std::string e = error_of([&] {
    convert::to_log(table({"timestamp", "tau"}, {us, tau}), o, "a.csv");
  });
  BOOST_TEST(contains(e, "a.csv: the time column 'timestamp' steps by 1000"), e);
  BOOST_TEST(contains(e, "--time-unit s, ms, us or ns"), e);
  o.time_unit = convert::TimeUnit::microseconds;
  BOOST_TEST(convert::to_log(table({"timestamp", "tau"}, {us, tau}), o, "a.csv").sample_rate_hz ==
             1000.0);
  o.time_unit = convert::TimeUnit::automatic;
  const auto log = convert::to_log(table({"time_ns", "tau"}, {ns, tau}), o, "b.csv");
  BOOST_TEST(log.sample_rate_hz == 500.0);
  BOOST_TEST(log.time_ms[1] - log.time_ms[0] == 2);
  // Explicit ms on nanosecond stamps: 0.0005 Hz, refused before anything is resampled.
  o.time_unit = convert::TimeUnit::milliseconds, o.resample_hz = 1000;
  BOOST_TEST(contains(error_of([&] {
                        convert::to_log(table({"t", "tau"}, {ns, tau}), o, "c.csv");
                      }),
                      "c.csv: 0.0005 Hz is below 10 Hz"));
}

// --joint-ids names each column once; events that label nothing are counted for the warning.
BOOST_AUTO_TEST_CASE(joint_ids_once_and_events_outside_the_log) {
  std::vector<double> t, a, b;
  for (int i = 0; i < 200; ++i) t.push_back(i), a.push_back(0.1 * i), b.push_back(-0.1 * i);
  convert::ConvertOptions o;
  o.joint_ids = {3, 3};
  BOOST_TEST(error_of([&] {
               convert::to_log(table({"time_ms", "a", "b"}, {t, a, b}), o, "x.csv");
             }) == "--joint-ids: 3 is given twice (every torque column is one joint)");
  o.joint_ids = {3, 4};
  o.events = {{50, 60, 2, -1, 0.0, "in"},
              {5000, 6000, 2, -1, 0.0, "after"},
              {-90, -10, 1, -1, 0.0, "before"}};
  convert::ConvertReport r;
  const auto log = convert::to_log(table({"time_ms", "a", "b"}, {t, a, b}), o, "x.csv", &r);
  BOOST_TEST(r.events == 3u);
  BOOST_TEST(r.events_outside == 2u);
  BOOST_TEST(log.label[55] == 2);
  BOOST_TEST(log.joint_ids == (std::vector<int>{3, 4}));
}

// --label-map: each value given replaces the default's class, a class no value maps to is left
// out (so 1=collision makes a two-class log, the Doosan arm's 0/1 labels), --classes says it
// outright; the log's labels are class ids (Collision 2) and the log records its class set.
BOOST_AUTO_TEST_CASE(a_label_map_makes_two_class_logs) {
  convert::ConvertOptions o;
  convert::parse_label_map(o, {"1=collision"}, "");
  BOOST_TEST((o.classes == ClassSet::two));
  BOOST_TEST((o.label_map == std::map<int, int>{{0, 0}, {1, 2}, {2, 2}, {3, 2}}));
  o = {};
  convert::parse_label_map(o, {"5=collision,7=No Contact", "0=contact"}, "");
  BOOST_TEST((o.classes == ClassSet::three)); // 0 is Contact now: three classes
  BOOST_TEST((o.label_map == std::map<int, int>{{0, 1}, {1, 1}, {2, 2}, {3, 3}, {5, 2}, {7, 0}}));
  o = {};
  convert::parse_label_map(o, {"1=collision"}, "three");
  BOOST_TEST((o.classes == ClassSet::three));
  BOOST_TEST(error_of([&] { convert::parse_label_map(o, {}, "two"); }) ==
             "--classes two: --label-map maps a value to contact (two classes are no_contact and "
             "collision)");
  BOOST_TEST(error_of([&] { convert::parse_label_map(o, {"1=bump"}, ""); }) ==
             "--label-map: 'bump' is no class (no_contact, contact, collision)");
  BOOST_TEST(error_of([&] { convert::parse_label_map(o, {"collision"}, ""); }) ==
             "--label-map: 'collision' is not VALUE=CLASS (e.g. 1=collision)");

  // A 0/1 label column through to_log: 1 becomes Collision (2), the log has two classes.
  convert::ConvertOptions c;
  c.label_column = "collision";
  convert::parse_label_map(c, {"1=collision"}, "");
  std::vector<double> t, tau, y;
  for (int i = 0; i < 40; ++i)
    t.push_back(0.01 * i), tau.push_back(std::sin(i)), y.push_back(i >= 20 && i < 30 ? 1 : 0);
  auto log = convert::to_log(table({"time_s", "tau_ext_1", "collision"}, {t, tau, y}), c, "d.csv");
  BOOST_TEST((log.classes == ClassSet::two));
  BOOST_TEST(log.sample_rate_hz == 100.0);
  for (int i = 0; i < 40; ++i) BOOST_TEST(log.label[std::size_t(i)] == (i >= 20 && i < 30 ? 2 : 0));
  y[5] = 4; // a value the map does not name
  BOOST_TEST(contains(
      error_of([&] {
        convert::to_log(table({"time_s", "tau_ext_1", "collision"}, {t, tau, y}), c, "d.csv");
      }),
      "column 'collision': label 4 is not a label value (0, 1, 2, 3; --label-map "
      "gives others)"));
}
