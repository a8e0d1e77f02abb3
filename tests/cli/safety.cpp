// What the programs do with a user's files and output streams (docs/reliability.md): refuse, in
// one line and before the work, an output that would replace a directory they did not write, an
// input, or the working directory; exit 1 when standard output could not be written.
#include "cli_common.hpp"

#include <filesystem>
#include <fstream>
#include <string>

using namespace cacc::test;
namespace fs = std::filesystem;

namespace {
bool has(const std::string& s, const std::string& part) { return s.find(part) != s.npos; }
const std::string shipped = std::string(CACC_SOURCE_DIR) + "/models/default.h5";
} // namespace

BOOST_AUTO_TEST_SUITE(safe_outputs)

BOOST_AUTO_TEST_CASE(outputs_refused_before_the_work_and_nothing_lost) {
  TempDir d;
  const fs::path mine = fs::path(d / "mine");
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  // cacc-export --out DIR deleted DIR.
  auto r = run("cacc-export --model " + shipped + " --out " + mine.string());
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "cacc-export: error: " + mine.string() + ": is a directory"), r.output);
  BOOST_TEST(lines(r.output) == 1u, r.output);
  BOOST_TEST(read_text(mine / "notes.txt") == "keep me");
  // cacc-calibrate --logs v.h5 --out v.h5 overwrote its input.
  std::ofstream(d / "v.h5") << "a log";
  r = run("cacc-calibrate --model " + shipped + " --logs " + (d / "v.h5") + " --out " +
          (d / "v.h5"));
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(has(r.output, "is an input of this run"), r.output);
  BOOST_TEST(read_text(d / "v.h5") == "a log");
  // cacc-dataset --force: never a directory it did not write, never the working directory.
  std::ofstream(d / "log.h5") << "not read: refused first";
  for (const std::string& out : {mine.string(), std::string(".")}) {
    r = run("sh -c 'cd " + mine.string() + " && " + CACC_BIN_DIR + "/cacc-dataset --logs " +
            (d / "log.h5") + " --force --out " + out + "'");
    BOOST_TEST(r.status == 1, r.output);
    BOOST_TEST(lines(r.output) == 1u, r.output);
    BOOST_TEST((has(r.output, "a directory cacc did not write") ||
                has(r.output, "is the working directory")),
               r.output);
  }
  BOOST_TEST(read_text(mine / "notes.txt") == "keep me");
}

// `cacc-replay --json > r.json` on a full disk left an empty file and exit 0.
BOOST_AUTO_TEST_CASE(a_lost_standard_output_fails_the_run) {
  for (const std::string& p : {"cacc-replay", "cacc-export", "cacc-dataset"}) {
    const auto r = run("sh -c '" + std::string(CACC_BIN_DIR) + "/" + p + " --help > /dev/full'");
    BOOST_TEST(r.status == 1, p << ": " << r.output);
    BOOST_TEST(
        has(r.output, p + ": error: standard output: cannot write (No space left on device)"),
        r.output);
  }
}

BOOST_AUTO_TEST_SUITE_END()
