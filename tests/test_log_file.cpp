// Torque logs: a log written by h5py reads as written; round trips; bad logs fail clearly.
#define BOOST_TEST_MODULE log_file
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/staging.hpp"
#include "common/files.hpp"
#include "error_of.hpp"
#include "memory_cap.hpp"

#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace cacc;
namespace fs = std::filesystem;

namespace {
std::string fixture() { return test::fixture("log_h5py.h5"); }
using test::TempDir;

std::string error_of(const std::string& path, const io::LogReadOptions& o = {}) {
  try {
    io::read_log(path, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != s.npos; }

/// A log with one 2-D dataset `name` of the given rows x cols values (row-major).
void write_raw(const std::string& path, const std::string& name, std::size_t rows, std::size_t cols,
               const std::vector<double>& v) {
  h5::File f = h5::File::create(path);
  h5::write_array<double>(f.id(), name, {rows, cols}, v.data(), path);
  f.close();
}
} // namespace

BOOST_AUTO_TEST_SUITE(log_file)

// libhdf5 wrote through a null pointer when its allocations failed (ulimit -v: a segfault in
// H5AC_create opening a file, cacc-replay at a 30 MB cap). Read and write a log in children whose
// address space is capped 1 to 24 MB above what they use, in steps of 192 kB (without the
// fix, several of them died of SIGSEGV): each either works or fails in one line
// naming the file, none dies of a signal (not under the sanitizers: their shadow memory does not
// fit any cap).
BOOST_AUTO_TEST_CASE(short_of_memory_hdf5_fails_in_one_line_never_a_crash) {
#ifdef CACC_SANITIZED
  BOOST_TEST_MESSAGE("skipped under the sanitizers");
#else
  const TempDir d;
  const std::string out = (d.path / "copy.h5").string();
  int refused = 0, worked = 0;
  for (std::size_t kb = 1024; kb <= 24 * 1024; kb += 192) {
    const int status = test::wait_status_under_cap(kb << 10, [&] {
      try {
        io::write_log(out, io::read_log(fixture()));
        return 0;
      } catch (const Error& e) {
        const std::string w = e.what();
        return has(w, "not enough memory") && (has(w, fixture()) || has(w, out)) ? 1 : 3;
      } catch (const std::bad_alloc&) {
        return 1; // (the apps: "out of memory: ...", in one line)
      } catch (...) {
        return 4;
      }
    });
    BOOST_TEST_REQUIRE(WIFEXITED(status),
                       "+" << kb << " kB: the child died of signal " << WTERMSIG(status));
    // (Boost.Test's own handler turns a SIGSEGV in the child into exit 201)
    BOOST_TEST(WEXITSTATUS(status) <= 1, "+" << kb << " kB: exit " << WEXITSTATUS(status));
    (WEXITSTATUS(status) == 0 ? worked : refused) += 1;
  }
  BOOST_TEST(refused > 0); // the smallest caps are too small
  BOOST_TEST(worked > 0);  // the largest are not
#endif
}

BOOST_AUTO_TEST_CASE(reads_a_log_written_by_h5py) {
  const auto log = io::read_log(fixture());
  BOOST_TEST(log.samples() == 500u);
  BOOST_TEST(log.joints() == 7u);
  BOOST_TEST(log.joint_ids.front() == 11);
  BOOST_TEST(log.joint_names.back() == "left_arm_6");
  BOOST_TEST(log.sample_rate_hz == 1000.0);
  BOOST_TEST(log.time_ms.front() == 1000);
  BOOST_TEST(log.label[150] == 1);
  BOOST_TEST(log.label[310] == 2);
  BOOST_TEST(log.label[250] == 0);
  BOOST_TEST_REQUIRE(log.events.size() == 2u);
  BOOST_TEST(log.events[1].description == "impact");
  BOOST_TEST(log.events[1].peak_force_n == 180.0);
  BOOST_TEST(log.events[1].link == 3);
  BOOST_TEST(log.column(13) == 2u);
  BOOST_TEST(log.index_at(1250) == 250u);
  BOOST_CHECK_THROW(log.column(99), Error);
}

BOOST_AUTO_TEST_CASE(reads_a_labs_own_dataset_by_path_and_columns) {
  io::LogReadOptions o;
  o.signal = "/alfred.telemetry/tau_ext";
  o.columns = {3, 7};
  const auto log = io::read_log(fixture(), o);
  BOOST_TEST(log.joints() == 2u);
  BOOST_TEST(log.joint_ids == (std::vector<int>{3, 7}));
  BOOST_TEST(log.time_ms[499] == 1499); // the file's own /time_ms
  o.columns = {10};
  BOOST_TEST(has(error_of(fixture(), o), "column 10 out of range (the signal has 10 columns)"));
}

BOOST_AUTO_TEST_CASE(round_trip) {
  TempDir d;
  auto log = io::read_log(fixture());
  io::write_log(d / "copy.h5", log);
  const auto back = io::read_log(d / "copy.h5");
  BOOST_TEST(back.tau == log.tau);
  BOOST_TEST(back.time_ms == log.time_ms);
  BOOST_TEST(back.label == log.label);
  BOOST_TEST(back.joint_names == log.joint_names);
  BOOST_TEST(back.events.size() == log.events.size());
  BOOST_TEST(back.events[0].description == "wipe 1");
  BOOST_TEST(back.q.empty()); // optional, and absent there
  // With the joint state: q and qd come back, column by column like the torques.
  log.q.resize(log.tau.size());
  log.qd.resize(log.tau.size());
  for (std::size_t i = 0; i < log.q.size(); ++i)
    log.q[i] = 0.001 * double(i), log.qd[i] = -double(i);
  io::write_log(d / "state.h5", log);
  io::LogReadOptions o;
  o.columns = {2, 5};
  const auto two = io::read_log(d / "state.h5", o);
  BOOST_TEST_REQUIRE(two.qd.size() == 2 * log.samples());
  BOOST_TEST(two.qd[1] == log.qd[5]);
  BOOST_TEST(two.q[2 * 10] == log.q[7 * 10 + 2]);
  o.joint_state = false; // what cacc-dataset reads: the torques and labels, no joint state
  const auto torques_only = io::read_log(d / "state.h5", o);
  BOOST_TEST(torques_only.q.empty());
  BOOST_TEST(torques_only.qd.empty());
  BOOST_TEST(torques_only.tau == two.tau);
  o.joint_state = true;
  log.qd.pop_back();
  BOOST_CHECK_THROW(io::write_log(d / "bad.h5", log), Error);
  log.qd.push_back(0);
  // Per-joint labels: column by column too; a value outside 0-3 is refused by name.
  log.joint_label.resize(log.tau.size());
  for (std::size_t i = 0; i < log.joint_label.size(); ++i)
    log.joint_label[i] = std::uint8_t(i % 7 % 4);
  io::write_log(d / "joints.h5", log);
  const auto labelled = io::read_log(d / "joints.h5", o);
  BOOST_TEST_REQUIRE(labelled.joint_label.size() == 2 * log.samples());
  BOOST_TEST(labelled.joint_label[2 * 3 + 1] == log.joint_label[3 * 7 + 5]); // 7 joints
  log.joint_label[15] = 4;
  io::write_log(d / "bad-label.h5", log);
  try {
    io::read_log(d / "bad-label.h5");
    BOOST_FAIL("a joint label of 4 was accepted");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()).find("bad-label.h5: joint_label 4 at sample 2") !=
                   std::string::npos,
               e.what());
  }
  log.joint_label.pop_back();
  BOOST_CHECK_THROW(io::write_log(d / "bad.h5", log), Error);
}

// A slice [start, end) is read by rows (HDF5 hyperslabs): the same as the whole log cut there,
// every per-sample dataset alike, and nothing outside it in memory.
BOOST_AUTO_TEST_CASE(a_slice_is_the_whole_log_cut) {
  TempDir d;
  auto log = io::read_log(fixture());
  log.q.resize(log.tau.size()), log.qd.resize(log.tau.size());
  log.joint_label.resize(log.tau.size());
  for (std::size_t i = 0; i < log.q.size(); ++i)
    log.q[i] = 0.5 * double(i), log.qd[i] = -double(i), log.joint_label[i] = std::uint8_t(i % 3);
  io::write_log(d / "l.h5", log);
  BOOST_REQUIRE(log.samples() > 40u);
  const std::int64_t t0 = log.time_ms[10], t1 = log.time_ms[30];
  io::LogReadOptions o;
  o.columns = {1, 4};
  const auto whole = io::read_log(d / "l.h5", o);
  o.start_ms = t0, o.end_ms = t1;
  const auto part = io::read_log(d / "l.h5", o);
  auto cut = whole;
  cut.keep(10, 30);
  BOOST_TEST(part.samples() == 20u);
  BOOST_TEST(part.time_ms == cut.time_ms);
  BOOST_TEST(part.tau == cut.tau);
  BOOST_TEST(part.label == cut.label);
  BOOST_TEST(part.joint_label == cut.joint_label);
  BOOST_TEST(part.q == cut.q);
  BOOST_TEST(part.qd == cut.qd);
  BOOST_TEST(part.joint_ids == whole.joint_ids);
  // One bound only, and a bound between samples.
  o.start_ms.reset();
  BOOST_TEST(io::read_log(d / "l.h5", o).samples() == 30u);
  o.start_ms = t0 + 1, o.end_ms.reset();
  BOOST_TEST(io::read_log(d / "l.h5", o).time_ms.front() == log.time_ms[11]);
  // A slice without samples: one line naming the log and its time.
  o.start_ms = log.time_ms.back() + 1;
  BOOST_TEST(error_of(d / "l.h5", o) ==
             (d / "l.h5") + ": no sample in [" + std::to_string(log.time_ms.back() + 1) +
                 ", end) ms (the log runs " + std::to_string(log.time_ms.front()) + ".." +
                 std::to_string(log.time_ms.back()) + " ms)");
}

BOOST_AUTO_TEST_CASE(non_finite_values) {
  TempDir d;
  std::vector<double> v = {NAN, 1, 2, 3, 4, 5, INFINITY, 7, 8, 9};
  write_raw(d / "nan.h5", "tau_ext", 5, 2, v);
  BOOST_TEST(has(error_of(d / "nan.h5"), "non-finite value at sample 0, joint 0"));
  io::LogReadOptions hold;
  hold.non_finite = io::NonFinite::hold;
  const auto log = io::read_log(d / "nan.h5", hold);
  BOOST_TEST(log.at(0, 0) == 2.0); // leading run: the first finite value
  BOOST_TEST(log.at(3, 0) == 4.0); // sample 3 (Inf) holds sample 2
  BOOST_TEST(log.time_ms[4] == 4); // no /time_ms: samples at 1 kHz
  write_raw(d / "allnan.h5", "tau_ext", 2, 1, {NAN, NAN});
  BOOST_TEST(has(error_of(d / "allnan.h5", hold), "has no finite value"));
}

BOOST_AUTO_TEST_CASE(bad_logs) {
  TempDir d;
  BOOST_TEST(has(error_of(d / "missing.h5"), "no such file"));
  std::ofstream(d / "junk.h5") << "junk";
  BOOST_TEST(has(error_of(d / "junk.h5"), "not a readable HDF5 file"));
  {
    h5::File f = h5::File::create(d / "rank.h5");
    std::vector<double> v(10);
    h5::write_array<double>(f.id(), "tau_ext", {10}, v.data(), "");
    f.close();
  }
  BOOST_TEST(has(error_of(d / "rank.h5"), "tau_ext has shape [10], expected [samples, joints]"));
  { // a scalar (rank 0): the fuzz target's finding, a read of its first dimension that is none
    h5::File f = h5::File::create(d / "scalar.h5");
    const double v = 1;
    h5::write_array<double>(f.id(), "tau_ext", {}, &v, "");
    f.close();
  }
  BOOST_TEST(has(error_of(d / "scalar.h5"), "tau_ext has shape [], expected [samples, joints]"));
  write_raw(d / "other.h5", "something", 2, 2, {1, 2, 3, 4});
  BOOST_TEST(has(error_of(d / "other.h5"), "missing dataset /tau_ext"));
  {
    h5::File f = h5::File::create(d / "time.h5");
    std::vector<double> v(6);
    std::vector<std::int64_t> t = {0, 1, 1};
    h5::write_array<double>(f.id(), "tau_ext", {3, 2}, v.data(), "");
    h5::write_array<std::int64_t>(f.id(), "time_ms", {3}, t.data(), "");
    f.close();
  }
  BOOST_TEST(has(error_of(d / "time.h5"), "time_ms is not increasing at sample 2"));
  // Truncated copies of a good log.
  std::ifstream in(fixture(), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  for (double frac : {0.1, 0.6, 0.95}) {
    std::ofstream(d / "cut.h5", std::ios::binary)
        << bytes.substr(0, std::size_t(bytes.size() * frac));
    BOOST_TEST(!error_of(d / "cut.h5").empty(), "truncated to " << frac);
  }
}

// Found or anticipated by the fuzz targets (tests/fuzz): what a file claims is checked before
// anything is allocated for it or looked up by it.
BOOST_AUTO_TEST_CASE(claims_a_file_cannot_back_are_refused) {
  TempDir d;
  {
    h5::File f = h5::File::create(d / "dup.h5");
    std::vector<double> v(6, 0.1);
    h5::write_array<double>(f.id(), "tau_ext", {3, 2}, v.data(), "");
    h5::Handle ds(H5Dopen2(f.id(), "tau_ext", H5P_DEFAULT), H5Dclose);
    h5::write_numeric_attrs<std::int64_t>(ds.get(), "joint_ids", {14, 14}, false, "");
    f.close();
  }
  BOOST_TEST(has(error_of(d / "dup.h5"), "joint id 14 appears twice in joint_ids"));
  {
    // 2^40 x 7 values in chunks that were never written: a 10 kB file claiming 61 TB.
    h5::File f = h5::File::create(d / "huge.h5");
    const hsize_t dims[2] = {hsize_t(1) << 40, 7}, chunk[2] = {1, 7};
    h5::Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), 2, chunk);
    h5::Handle ds(H5Dcreate2(f.id(), "tau_ext", H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
    f.close();
  }
  const std::string e = error_of(d / "huge.h5");
  BOOST_TEST((has(e, "claims [1099511627776, 7] values") && has(e, "memory")), e);
}

BOOST_AUTO_TEST_CASE(a_failed_write_says_why) {
  TempDir d;
  // errno is read where the failure happens ("cannot write (Success)" read it too late).
  std::string e;
  try {
    io::write_text_atomically(d / "no/such/dir/x.txt", [](std::ostream& os) { os << "x"; });
  } catch (const Error& x) {
    e = x.what();
  }
  BOOST_TEST(has(e, "x.txt: cannot create file (No such file or directory)"), e);
}

// A log is read from its own file only: an external link, external storage and a virtual
// dataset would read another file (a crafted log made cacc-convert copy any readable file).
BOOST_AUTO_TEST_CASE(other_files_are_never_read_through_a_log) {
  TempDir d;
  const std::string secret = d / "secret.h5", linked = d / "linked.h5", external = d / "ext.h5";
  write_raw(secret, "tau_ext", 100, 2, std::vector<double>(200, 1.0));
  { // /tau_ext an external link to the other file's dataset
    h5::File f = h5::File::create(linked);
    BOOST_REQUIRE(H5Lcreate_external(secret.c_str(), "/tau_ext", f.id(), "tau_ext", H5P_DEFAULT,
                                     H5P_DEFAULT) >= 0);
    f.close();
  }
  BOOST_TEST(H5Fopen(secret.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT) >= 0); // the target is readable
  const std::string e1 = error_of(linked);
  BOOST_TEST(has(e1, linked + ": "), e1);
  BOOST_TEST(has(e1, "external link"), e1);
  { // /tau_ext whose values live in a raw file beside it
    std::ofstream(fs::path(d / "raw.bin"), std::ios::binary) << std::string(1600, '\x01');
    h5::File f = h5::File::create(external);
    const hsize_t dims[2] = {100, 2};
    h5::Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    BOOST_REQUIRE(H5Pset_external(dcpl.get(), fs::path(d / "raw.bin").c_str(), 0, 1600) >= 0);
    h5::Handle ds(H5Dcreate2(f.id(), "tau_ext", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                             dcpl.get(), H5P_DEFAULT),
                  H5Dclose);
    BOOST_REQUIRE(ds.get() >= 0);
  }
  const std::string e2 = error_of(external);
  BOOST_TEST(has(e2, external + ": dataset /tau_ext keeps its values in other files"), e2);
}

// Outputs never delete what the run did not write, and are refused before the work.
BOOST_AUTO_TEST_CASE(outputs_never_replace_what_cacc_did_not_write) {
  TempDir d;
  const fs::path user = fs::path(d / "mine");
  fs::create_directories(user);
  std::ofstream(user / "notes.txt") << "keep me";
  bool worked = false;
  auto write_file = [&](const std::string& tmp) { worked = true, std::ofstream(tmp) << "x"; };
  // A file output at an existing directory (cacc-export --out DIR deleted DIR).
  BOOST_CHECK_THROW(io::write_atomically(user.string(), write_file), Error);
  BOOST_TEST(!worked);
  BOOST_TEST(test::read_text(user / "notes.txt") == "keep me");
  // A directory output at a directory cacc did not write (cacc-dataset --force deleted it).
  auto write_dir = [&](const std::string& tmp) {
    worked = true;
    std::ofstream(fs::path(tmp) / "Train.csv") << "new";
  };
  try {
    io::write_directory_atomically(user.string(), write_dir);
    BOOST_FAIL("replaced a user's directory");
  } catch (const Error& e) {
    BOOST_TEST(has(e.what(), user.string() + ": a directory cacc did not write"), e.what());
  }
  BOOST_TEST(!worked);
  BOOST_TEST(test::read_text(user / "notes.txt") == "keep me");
  // The working directory, or one that holds it, is never replaced (--out . --force).
  const fs::path here = fs::current_path();
  fs::current_path(user);
  const std::string e = [&] {
    try {
      io::check_output(".", true);
    } catch (const Error& x) {
      return std::string(x.what());
    }
    return std::string();
  }();
  fs::current_path(here);
  BOOST_TEST(has(e, "is the working directory or holds it"), e);
  // "ds/" is the directory ds; cacc's own output is replaced whole, in one step.
  const std::string ds = d / "ds/";
  io::write_directory_atomically(ds, write_dir);
  BOOST_TEST(test::read_text(fs::path(d / "ds") / "Train.csv") == "new");
  BOOST_TEST(fs::is_regular_file(fs::path(d / "ds") / io::output_marker));
  io::write_directory_atomically(
      ds, [](const std::string& tmp) { std::ofstream(fs::path(tmp) / "Test.csv") << "second"; });
  BOOST_TEST(!fs::exists(fs::path(d / "ds") / "Train.csv")); // the old run's files went with it
  BOOST_TEST(test::read_text(fs::path(d / "ds") / "Test.csv") == "second");
  std::size_t left = 0; // no temporary stays beside it
  for (const auto& entry : fs::directory_iterator(d.path))
    left += entry.path().filename().string().find(".tmp-") != std::string::npos;
  BOOST_TEST(left == 0u);
  // An output that is an input is refused, naming the flag.
  std::ofstream(d / "v.h5") << "log";
  try {
    io::check_not_input(d / "./v.h5", "--out", {d / "v.h5"});
    BOOST_FAIL("an input accepted as the output");
  } catch (const Error& x) {
    BOOST_TEST(has(x.what(), "--out "), x.what());
    BOOST_TEST(has(x.what(), "is an input of this run"), x.what());
  }
  BOOST_CHECK_NO_THROW(io::check_not_input(d / "w.h5", "--out", {d / "v.h5"}));
}

// One column twice is one sensor read as two joints.
BOOST_AUTO_TEST_CASE(a_column_named_twice_is_refused) {
  io::LogReadOptions o;
  o.columns = {0, 0, 1};
  const std::string e = error_of(fixture(), o);
  BOOST_TEST(has(e, ": --columns names column 0 twice"), e);
}

// A two-class log (No Contact, Collision): its class set is stored with its labels and read
// back; a Contact in it is refused on writing and on reading; an old log has three classes.
BOOST_AUTO_TEST_CASE(a_two_class_log_keeps_its_class_set) {
  TempDir d;
  auto log = io::read_log(fixture());
  BOOST_TEST((log.classes == ClassSet::three));
  for (auto& y : log.label) y = y == 1 ? 0 : y; // no Contact left
  log.classes = ClassSet::two;
  io::write_log(d / "two.h5", log);
  const auto back = io::read_log(d / "two.h5");
  BOOST_TEST((back.classes == ClassSet::two));
  BOOST_TEST(back.label == log.label);
  BOOST_TEST((class_names(back.classes) == std::vector<std::string>{"No Contact", "Collision"}));
  BOOST_TEST(class_index(2, ClassSet::two) == 1);
  BOOST_TEST(class_index(0, ClassSet::two) == 0);
  BOOST_TEST(class_id(1, ClassSet::two) == 2);
  BOOST_TEST(class_index(2, ClassSet::three) == 2);
  log.label[7] = 1;
  try {
    io::write_log(d / "bad.h5", log);
    BOOST_FAIL("a Contact in a two-class log was written");
  } catch (const Error& e) {
    BOOST_TEST(std::string(e.what()) ==
               d / "bad.h5" + ": label 1 at sample 7 is a Contact in a log of two classes");
  }
  BOOST_TEST(!fs::exists(d / "bad.h5"));
  // The attribute added to a file whose labels hold a Contact: refused on reading.
  log.classes = ClassSet::three;
  io::write_log(d / "mixed.h5", log);
  {
    const std::string p = d / "mixed.h5";
    h5::Handle f(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    h5::Handle ds(H5Dopen2(f.get(), "label", H5P_DEFAULT), H5Dclose);
    h5::write_string_attrs(ds.get(), "classes", class_names(ClassSet::two), false, "mixed.h5");
  }
  BOOST_TEST(has(error_of(d / "mixed.h5"),
                 "label 1 at sample 7 is a Contact, but the log's classes are No Contact and "
                 "Collision"),
             error_of(d / "mixed.h5"));
}

BOOST_AUTO_TEST_SUITE_END()

// A run's outputs appear together or not at all; the folder of a run that was killed (here: a
// process that has ended, its pid in the name) is removed by the next run into the directory,
// a live process's is left alone.
BOOST_AUTO_TEST_CASE(staged_outputs_appear_whole_and_a_killed_runs_are_cleared) {
  test::TempDir d;
  const std::string out = d / "out";
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0); // its pid is free now
  fs::create_directories(out + "/.cacc-staging.tmp-" + std::to_string(child) + "-00ff/images");
  const std::string live = out + "/.cacc-staging.tmp-" + std::to_string(::getpid()) + "-0000";
  fs::create_directories(live);
  {
    io::Staging st(out);
    BOOST_TEST(!fs::exists(out + "/.cacc-staging.tmp-" + std::to_string(child) + "-00ff"));
    BOOST_TEST(fs::exists(live));
    std::ofstream(st.path("a.txt")) << "a";
    std::ofstream(st.path("images/b.txt")) << "b";
    BOOST_TEST(!fs::exists(out + "/a.txt")); // not before the commit
    st.commit();
  }
  BOOST_TEST(fs::exists(out + "/a.txt"));
  BOOST_TEST(fs::exists(out + "/images/b.txt"));
  {
    io::Staging st(out); // a run that fails: nothing of it stays
    std::ofstream(st.path("c.txt")) << "c";
  }
  BOOST_TEST(!fs::exists(out + "/c.txt"));
  std::size_t hidden = 0;
  for (const auto& e : fs::directory_iterator(out))
    hidden += e.path().filename().string().rfind(".cacc-staging", 0) == 0;
  BOOST_TEST(hidden == 1u); // only the live process's
  // A target that is a directory fails the commit before anything moves (the other file too).
  fs::create_directories(out + "/d.txt");
  {
    io::Staging st(out);
    std::ofstream(st.path("a.txt")) << "new";
    std::ofstream(st.path("d.txt")) << "d";
    BOOST_TEST(test::error_of([&] { st.commit(); }) ==
               out + "/d.txt: is a directory, not a file; nothing was written");
  }
  std::string a;
  std::ifstream(out + "/a.txt") >> a;
  BOOST_TEST(a == "a"); // the earlier run's
  BOOST_TEST(fs::is_directory(out + "/d.txt"));
}
