// cacc-simulate and cacc-dataset: deterministic logs, dataset formats that agree, splits that
// do not leak, refusals.
#include "cacc/data.hpp"
#include "cacc/image.hpp"
#include "cli_common.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace cacc;
using namespace cacc::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(simulate_and_dataset)

BOOST_AUTO_TEST_CASE(simulate_is_deterministic_and_draws_its_log) {
  TempDir d;
  for (const char* name : {"a.h5", "b.h5"}) {
    const auto r = run("cacc-simulate --seed 5 --out " + d / name +
                       (name[0] == 'a' ? " --plot " + d / "a.png" : ""));
    BOOST_TEST_REQUIRE(r.status == 0, r.output);
  }
  const auto a = io::read_log(d / "a.h5"), b = io::read_log(d / "b.h5");
  BOOST_TEST(a.tau == b.tau);
  BOOST_TEST(a.joints() == 7u);
  const cv::Mat plot = cv::imread(d / "a.png");
  BOOST_TEST(plot.cols == 1600);
  BOOST_TEST(run("cacc-simulate --out " + d / "c.h5").status != 0); // --seed is required
  const struct {
    const char *args, *message;
  } bad[] = {{"--seed 1 --duration nan", "--duration: 'nan' is not a finite number"},
             {"--seed 1 --duration -1", "--duration: -1 is not >= 0"},
             {"--seed -1", "--seed: -1 is not >= 0"}};
  for (const auto& b : bad) {
    const auto r = run("cacc-simulate " + std::string(b.args) + " --out " + d / "c.h5");
    BOOST_TEST((r.status > 0 && r.status < 128), b.args << ": " << r.output);
    BOOST_TEST(r.output.find(b.message) != std::string::npos, b.args << ": " << r.output);
    BOOST_TEST(r.output.rfind("cacc-simulate: error: ", 0) == 0u, r.output);
    BOOST_TEST(lines(r.output) == 1u, r.output);
  }
  const auto bad_plot =
      run("cacc-simulate --seed 1 --out " + d / "c.h5" + " --plot " + d / "no/p.png");
  BOOST_TEST(bad_plot.status == 1);
  BOOST_TEST(bad_plot.output.find("no/p.png: cannot write there") != std::string::npos,
             bad_plot.output);
  BOOST_TEST(!fs::exists(d / "c.h5")); // checked before the log was written

  // --sensor-params overrides the calibrated sensing model; bad files are refused by name.
  d.write("full.json", "{\"collision_scale\": 1, \"_note\": \"comments start with _\"}");
  const auto full =
      run("cacc-simulate --seed 5 --out " + d / "full.h5" + " --sensor-params " + d / "full.json");
  BOOST_TEST_REQUIRE(full.status == 0, full.output);
  const auto scaled = io::read_log(d / "full.h5");
  for (const auto& e : scaled.events)
    if (e.cls == 2) BOOST_TEST(e.peak_force_n >= 30.0); // the unscaled draw: 30-250 N
  BOOST_TEST(scaled.tau != a.tau);
  const struct {
    const char *json, *message;
  } bad_params[] = {{"{\"bias\": [2, 1]}", "bias must be [lo, hi] with 0 <= lo <= hi"},
                    {"{\"nosuch\": 1}", "unknown sensor parameter 'nosuch'"},
                    {"{\"gain\": [0, 10]}", "gain must be positive"},
                    {"{\"impact_exponent\": 0}", "impact_exponent must be positive"},
                    {"{\"stick_slip\": -1}", "stick_slip must be a number >= 0"},
                    {"[1, 2", "not valid JSON"}};
  for (const auto& b : bad_params) {
    d.write("bad.json", b.json);
    const auto r =
        run("cacc-simulate --seed 1 --out " + d / "c.h5" + " --sensor-params " + d / "bad.json");
    BOOST_TEST(r.status == 1, b.json << ": " << r.output);
    BOOST_TEST(r.output.find("bad.json: " + std::string(b.message)) != std::string::npos,
               b.json << ": " << r.output);
    BOOST_TEST(lines(r.output) == 1u, r.output);
    BOOST_TEST(!fs::exists(d / "c.h5"));
  }
  const auto mixed = run("cacc-simulate --seed 1 --sensor legacy --out " + d / "c.h5" +
                         " --sensor-params " + d / "full.json");
  BOOST_TEST(mixed.status == 1, mixed.output);
  BOOST_TEST(lines(mixed.output) == 1u, mixed.output);
}

BOOST_AUTO_TEST_CASE(dataset_formats_agree_and_splits_do_not_leak) {
  TempDir d;
  for (int s : {1, 2, 3}) simulate(d, s);
  const std::string logs = " --logs " + d / "s1.h5" + " " + d / "s2.h5" + " " + d / "s3.h5";
  // (every window becomes a PNG in the thesis format, most of this suite's 173 s in the CI's
  // sanitizer stage: there one window in 100 ms, in the Release build one in 25)
  const std::string opts = std::string(" --joints 2 4 --stride ") + (sanitized ? "100" : "25") +
                           " --block-ms 1000 --test-fraction 0.3 --seed 4";
  // What a killed earlier run left (its process is gone): cleaned by the next run.
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  BOOST_TEST_REQUIRE(dead > 0);
  waitpid(dead, nullptr, 0);
  d.write("thesis.tmp-" + std::to_string(dead) + "/Train.csv", "half");
  auto r = run("cacc-dataset" + logs + opts + " --out " + d / "thesis");
  BOOST_TEST(!fs::exists(d / ("thesis.tmp-" + std::to_string(dead))));
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  r = run("cacc-dataset" + logs + opts + " --out " + d / "t.h5");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);

  const auto train = data::read_thesis_dataset(d / "thesis", "Train");
  const auto test = data::read_thesis_dataset(d / "thesis", "Test", false);
  const auto h5 = data::read_tensor_dataset(d / "t.h5");
  BOOST_TEST(h5.size() == train.samples.size() + test.samples.size());
  BOOST_TEST(h5.class_names.size() == 3u);
  // The same windows in the same order: Train rows, then Test rows, of the h5 match the CSVs,
  // and the h5 tensors equal the images' preprocessing.
  std::size_t ti = 0, si = 0, checked = 0;
  for (std::size_t i = 0; i < h5.size(); ++i) {
    const auto& s = h5.split[i] == 0 ? train.samples[ti++] : test.samples[si++];
    BOOST_TEST(int(h5.y[i]) == s.class_id);
    BOOST_TEST(s.window.joint == h5.joint[i]);
    BOOST_TEST(s.window.ms == h5.ms[i]);
    if (i % 97 == 0) {
      std::vector<float> x(h5.shape.size());
      image::preprocess(image::load_rgb(s.path), {}, x);
      BOOST_TEST(std::equal(x.begin(), x.end(), h5.x.begin() + std::ptrdiff_t(i * x.size())),
                 s.path);
      ++checked;
    }
  }
  BOOST_TEST(checked > 3u);
  // No sample on both sides: Train and Test windows of one log are at least a window apart.
  // (Counted, then asserted once: an assertion per pair took minutes under the sanitizers.)
  std::size_t pairs = 0, closer = 0;
  for (std::size_t i = 0; i < h5.size(); ++i)
    for (std::size_t j = 0; j < h5.size(); ++j)
      if (h5.split[i] == 0 && h5.split[j] == 1 && h5.log[i] == h5.log[j])
        ++pairs, closer += std::abs(h5.ms[i] - h5.ms[j]) < 100;
  BOOST_TEST(pairs > 0u);
  BOOST_TEST(closer == 0u);
}

BOOST_AUTO_TEST_CASE(dataset_refuses_clearly) {
  TempDir d;
  BOOST_TEST_REQUIRE(run("cacc-simulate --seed 1 --out " + d / "s1.h5").status == 0);
  std::ofstream(d / "exists.h5") << "x";
  auto unlabelled = io::read_log(d / "s1.h5");
  unlabelled.label.clear();
  io::write_log(d / "unlabelled.h5", unlabelled);
  struct Case {
    std::string args, message;
  } cases[] = {
      {"--logs " + d / "s1.h5" + " --out " + d / "exists.h5", "exists (use --force"},
      {"--logs " + d / "s1.h5" + " --joints 42 --out " + d / "o.h5", "no joint 42"},
      {"--logs " + d / "none.h5" + " --out " + d / "o.h5", "no such file"},
      {"--logs " + d / "unlabelled.h5" + " --out " + d / "o.h5", "has no /label"},
      {"--logs " + d / "s1.h5" + " --test-fraction 0.6 --predict-fraction 0.5 --out " + d / "o.h5",
       "fractions"},
      {"--logs " + d / "s1.h5" + " --test-fraction 1.2 --out " + d / "o.h5",
       "--test-fraction: 1.2 is not >= 0 and <= 1"},
      {"--logs " + d / "s1.h5" + " --test-fraction nan --out " + d / "o.h5",
       "'nan' is not a finite number"},
      {"--logs " + d / "s1.h5" + " --clahe-tiles 0 --out " + d / "o.h5", "--clahe-tiles: 0 is not"},
      {"--logs " + d / "s1.h5" + " --seed -1 --out " + d / "o.h5", "--seed: -1 is not >= 0"},
      // 1 kHz windows of 7 joints, 32 x 32 x 3 floats each: far above 1 MB, said before the work
      {"--logs " + d / "s1.h5" + " --max-memory-mb 1 --out " + d / "o.h5",
       " GB of memory, more than --max-memory-mb's 1 MB"},
  };
  for (const auto& c : cases) {
    const auto r = run("cacc-dataset " + c.args);
    BOOST_TEST(r.status != 0, c.args);
    BOOST_TEST(r.output.find(c.message) != std::string::npos, c.args << ": " << r.output);
    BOOST_TEST(!fs::exists(d / "o.h5"));
  }
}

// A full disk, made by a file-size limit (writes past it fail with EFBIG; SIGXFSZ ignored): one
// line naming the file the user asked for, exit 1 (it was a segfault in HDF5's exit handler
// after the message, and in H5Fclose for a small model), and neither the output nor its
// temporary left behind.
BOOST_AUTO_TEST_CASE(a_full_disk_fails_in_one_line_and_leaves_nothing) {
  TempDir d;
  simulate(d, 1);
  const std::string limited =
      "sh -c \"trap '' XFSZ; ulimit -f 64; exec " + std::string(CACC_BIN_DIR);
  struct Case {
    std::string args, out;
  } cases[] = {
      {"/cacc-dataset --logs " + d / "s1.h5" + " --joints 2 --stride 20 --out " + d / "o.h5",
       d / "o.h5"},
      {"/cacc-simulate --seed 2 --out " + d / "s2.h5", d / "s2.h5"},
      // the plot cannot be written: no log either
      {"/cacc-simulate --seed 2 --out " + d / "s3.h5" + " --plot " + d / "s3.png", d / "s3.png"},
      // A small model (82 kB as an ensemble of two): HDF5 segfaulted closing it after the failed
      // write (rc 139), where the others fail earlier.
      {"/cacc-ensemble --models " + std::string(CACC_SOURCE_DIR) + "/models/default-image.h5 " +
           CACC_SOURCE_DIR + "/models/default-image.h5 --out " + d / "e.h5",
       d / "e.h5"},
  };
  for (const auto& c : cases) {
    const auto r = run(limited + c.args + "\"");
    BOOST_TEST(r.status == 1, c.args << ": " << r.output);
    const std::string last = r.output.substr(
        r.output.rfind("error: ") == std::string::npos ? 0 : r.output.rfind("error: "));
    BOOST_TEST(lines(last) == 1u, r.output);
    BOOST_TEST(last.find(c.out + ": ") != std::string::npos, r.output);
    BOOST_TEST(last.find(".tmp-") == std::string::npos, r.output);
    BOOST_TEST(!fs::exists(c.out));
    for (const auto& e : fs::directory_iterator(d.path))
      BOOST_TEST(e.path().string().find(".tmp-") == std::string::npos, e.path());
  }
  BOOST_TEST(!fs::exists(d / "s3.h5"));
}

BOOST_AUTO_TEST_SUITE_END()
