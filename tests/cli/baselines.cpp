// cacc-threshold (the thesis's pixel thresholds) and cacc-baseline (observer thresholds beside
// a model).
#include "cli_common.hpp"
#include "thesis_data.hpp"

#include <filesystem>
#include <fstream>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(cacc_threshold)

BOOST_AUTO_TEST_CASE(reproduces_the_thesis_table_on_its_images, *test::needs_thesis_data()) {
  const auto r =
      run("cacc-threshold --dataset " + std::string(CACC_THESIS_DATA) + " --split Train");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  // The thesis's Table 3.2 averages, which its own grayscale.py reproduces on these images.
  for (const char* want : {"pixel 1 average accuracy: 49.2 %", "pixel 2 average accuracy: 44.8 %",
                           "pixel 3 average accuracy: 68.7 %"})
    BOOST_TEST(r.output.find(want) != std::string::npos, want << " not in\n" << r.output);
}

BOOST_AUTO_TEST_CASE(refuses_what_it_cannot_read) {
  TempDir d;
  fs::create_directories(d / "ds/Train/0");
  std::ofstream(d / "ds/labels.csv") << "ClassId;Label\n0;No Contact\n1;Contact\n2;Collision\n";
  std::ofstream(d / "ds/Train.csv") << "Width;Height;ClassId;Path\n573;420;0;Train/0/a.png\n";
  std::ofstream(d / "ds/Train/0/a.png") << "junk";
  auto r = run("cacc-threshold --dataset " + d / "ds");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(r.output.find("a.png: not a readable image") != std::string::npos, r.output);
  r = run("cacc-threshold --dataset " + d / "ds" + " --split Test");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(r.output.find("Test.csv: cannot open") != std::string::npos, r.output);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(cacc_baseline)

BOOST_AUTO_TEST_CASE(scores_thresholds_and_a_model_side_by_side) {
  TempDir d;
  for (int s : {7, 8}) simulate(d, s);
  auto r = run("cacc-baseline --train-logs " + d / "s7.h5" + " --test-logs " + d / "s8.h5" +
               " --model " + test::fixture("thesis_net.model.h5") +
               (sanitized ? " --stride 500" : " --stride 50") + " --out " + d / "bl");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  for (const char* m :
       {"observer, constant threshold", "observer, time-varying thr.", "CNN thesis_net.model.h5"})
    BOOST_TEST(r.output.find(m) != std::string::npos, m << " not in\n" << r.output);
  BOOST_TEST(fs::exists(d / "bl/report.txt"));
  r = run("cacc-baseline --train-logs " + d / "s7.h5" + " --test-logs " + d / "none.h5");
  BOOST_TEST(r.status != 0);
  BOOST_TEST(lines(r.output) == 1u, r.output);
}

BOOST_AUTO_TEST_SUITE_END()
