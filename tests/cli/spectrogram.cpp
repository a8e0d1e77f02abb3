// cacc-spectrogram: the thesis code's images of the same log, and its refusals.
#include "cli_common.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(cacc_spectrogram)

BOOST_AUTO_TEST_CASE(images_equal_the_thesis_code_on_the_same_log) {
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5");
  for (const char* range : {"--start 1100 --end 1103", "--start 1310 --end 1311"}) {
    const auto r =
        run("cacc-spectrogram --log " + log + " --joint 14 " + range + " --out " + d / "out");
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
  }
  for (int ms : {1100, 1101, 1102, 1310}) {
    const std::string name = "window_tau_ext_14_spec_" + std::to_string(ms) + ".png";
    const cv::Mat want =
        cv::imread(test::fixture("spec_from_log/joint14_ms" + std::to_string(ms) + ".png"),
                   cv::IMREAD_UNCHANGED);
    const cv::Mat got = cv::imread(d / ("out/" + name), cv::IMREAD_UNCHANGED);
    BOOST_TEST_REQUIRE(got.size() == want.size(), name);
    BOOST_TEST_REQUIRE(got.type() == want.type(), name);
    cv::Mat diff;
    cv::absdiff(got, want, diff);
    const double off = double(cv::countNonZero(diff.reshape(1) > 1)) / double(diff.total() * 4);
    BOOST_TEST(off <= 0.001, name << ": " << off * 100 << "% of values off by more than 1");
  }
}

BOOST_AUTO_TEST_CASE(bad_requests_fail_in_one_line) {
  TempDir d;
  const std::string log = test::fixture("log_h5py.h5");
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--log " + log + " --joint 9 --start 1100 --end 1101", "no joint 9"},
      {"--log " + log + " --joint 14 --start 1000 --end 1101", "outside the log"},
      {"--log " + log + " --joint 14 --start 1200 --end 1100", "--end must be after --start"},
      {"--log " + d / "none.h5" + " --joint 14 --start 1100 --end 1101", "no such file"},
      {"--log " + log + " --signal /nope --joint 14 --start 1100 --end 1101",
       "missing dataset /nope"},
  };
  for (const auto& c : cases) {
    const auto r = run("cacc-spectrogram " + c.args + " --out " + d / "out");
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(lines(r.output) == 1u, r.output);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, r.output);
    BOOST_TEST(!fs::exists(d / "out"), c.args);
  }
}

BOOST_AUTO_TEST_SUITE_END()
