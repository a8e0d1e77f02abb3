// cacc-tune --backend mpi under `mpirun --oversubscribe -np 3` on one machine: the same trials as
// the local backend with the same seed; a worker killed mid-trial and the search still
// completes; rank 0 killed and `--resume` repeats no finished trial.
#define BOOST_TEST_MODULE tune_mpi
#include "cli_common.hpp"
#include "tune_fixture.hpp"

#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <map>
#include <thread>

using namespace cacc::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<json> trial_log(const std::string& path) {
  std::vector<json> v;
  std::ifstream is(path);
  for (std::string l; std::getline(is, l);) v.push_back(json::parse(l));
  return v;
}

std::string slurp(const std::string& path) {
  std::ifstream is(path);
  return {std::istreambuf_iterator<char>(is), {}};
}

/// completed trials: config -> objective
std::map<std::string, double> completed(const std::vector<json>& log) {
  std::map<std::string, double> m;
  for (const auto& j : log)
    if (j["status"] == "completed") {
      BOOST_TEST(!m.count(j["config"].dump()), "ran twice: " << j["config"].dump());
      m[j["config"].dump()] = j["objective"].get<double>();
    }
  return m;
}

/// The pid of the cacc-tune rank `rank` working in `work_dir`, or -1.
pid_t rank_pid(const std::string& work_dir, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    if (cmd.find("cacc-tune") == std::string::npos || cmd.find(work_dir) == std::string::npos)
      continue;
    const std::string env = slurp(e.path() / "environ");
    for (std::size_t at = 0; at < env.size(); at = env.find('\0', at) + 1) {
      if (env.compare(at, want.size() + 1, want + '\0') == 0) return pid_t(std::stoi(name));
      if (env.find('\0', at) == std::string::npos) break;
    }
  }
  return -1;
}

/// Kills every process whose command line names `dir` (what a failed case leaves running).
void kill_all_in(const std::string& dir) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (slurp(e.path() / "cmdline").find(dir) != std::string::npos && std::stoi(name) != getpid())
      kill(std::stoi(name), SIGKILL);
  }
}

/// Waits (up to a limit) until pred() holds.
template <class F>
bool wait_until(F pred, int seconds = 300) {
  for (int k = 0; k < seconds * 10; ++k) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::size_t count_status(const std::string& path, const std::string& status) {
  std::size_t n = 0;
  for (const auto& j : trial_log(path)) n += j["status"] == status;
  return n;
}

struct Setup {
  TempDir d;
  std::string tune, mpirun;
  Setup() {
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1); // CI runs as root
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    make_tune_dataset(d);
    write_tune_space(d, "[0.03, 0.01, 0.003, 0.001, 0.0003]");
    tune = std::string(CACC_BIN_DIR) + "/cacc-tune --dataset " + d / "ds.h5" + " --space " +
           d / "space.json" + " --threads 1 --seed 3 --cache-dir " + d / "cache" + " ";
    mpirun = std::string(CACC_MPIEXEC) + " --oversubscribe --enable-recovery -np 3 ";
  }
  ~Setup() { kill_all_in(d.path.string()); }
  /// Starts a command in the background; its output goes to OUT.log, its status to OUT.rc.
  void start(const std::string& cmd, const std::string& out) const {
    const std::string sh = "sh -c '(" + cmd + " > " + d / (out + ".log") + " 2>&1; echo $? > " +
                           d / (out + ".rc") + ") &'";
    BOOST_TEST_REQUIRE(std::system(sh.c_str()) == 0);
  }
  int wait_for(const std::string& out) const {
    BOOST_TEST_REQUIRE(wait_until([&] {
                         return fs::exists(d / (out + ".rc")) && !slurp(d / (out + ".rc")).empty();
                       }),
                       out << " did not end:\n"
                           << slurp(d / (out + ".log")));
    return std::stoi(slurp(d / (out + ".rc")));
  }
};

Setup& setup() {
  static Setup s; // one dataset and one compiled candidate for every case
  return s;
}

} // namespace

BOOST_AUTO_TEST_SUITE(cacc_tune_mpi)

BOOST_AUTO_TEST_CASE(the_same_trials_as_the_local_backend) {
  Setup& s = setup();
  const std::string args = "--max-epochs 2 --optimiser random --max-trials 4 ";
  auto local = run("sh -c '" + s.tune + args + "--work-dir " + s.d / "local" + "'");
  BOOST_TEST_REQUIRE(local.status == 0, local.output);
  auto mpi =
      run("sh -c '" + s.mpirun + s.tune + args + "--backend mpi --work-dir " + s.d / "mpi" + "'");
  BOOST_TEST_REQUIRE(mpi.status == 0, mpi.output);
  const auto a = completed(trial_log(s.d / "local/trials.jsonl"));
  const auto b = completed(trial_log(s.d / "mpi/trials.jsonl"));
  BOOST_TEST(a.size() == 4u);
  BOOST_TEST(b.size() == 4u);
  for (const auto& [config, objective] : a) { // one thread a trial: the very same numbers
    BOOST_TEST_REQUIRE(b.count(config), config << " only in the local search");
    BOOST_TEST(b.at(config) == objective, config);
  }
  // both ranks worked, and the summary says where their time went
  BOOST_TEST(mpi.output.find("on rank 1") != std::string::npos, mpi.output);
  BOOST_TEST(mpi.output.find("on rank 2") != std::string::npos, mpi.output);
  BOOST_TEST(mpi.output.find("worker rank=1 trials=") != std::string::npos, mpi.output);
  BOOST_TEST(slurp(s.d / "mpi/report.txt").find("workers=2 compile=") != std::string::npos);
  BOOST_TEST(fs::exists(s.d / "mpi/best.hpp"));
}

BOOST_AUTO_TEST_CASE(a_worker_killed_mid_trial_and_the_search_completes) {
  Setup& s = setup();
  const std::string w = s.d / "lost";
  s.start(s.mpirun + s.tune +
              "--max-epochs 40 --max-trials 4 --backend mpi --worker-timeout 3 --retries 1 "
              "--work-dir " +
              w,
          "lost");
  // a trial on rank 2 is training: kill that rank (its trainer dies with it)
  BOOST_TEST_REQUIRE(
      wait_until([&] { return slurp(s.d / "lost.log").find("on rank 2") != std::string::npos; }));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const pid_t victim = rank_pid(w, 2);
  BOOST_TEST_REQUIRE(victim > 0);
  BOOST_TEST_REQUIRE(kill(victim, SIGKILL) == 0);
  const int rc = s.wait_for("lost");
  const std::string out = slurp(s.d / "lost.log");
  BOOST_TEST(rc == 0, out);
  BOOST_TEST(out.find("[rank 2] lost") != std::string::npos, out);
  const auto log = trial_log(w + "/trials.jsonl");
  BOOST_TEST(completed(log).size() == 4u, out); // the lost trial ran again, on rank 1
  std::size_t retried = 0;
  for (const auto& j : log)
    if (j["status"] == "retrying") {
      ++retried;
      BOOST_TEST(j["error"].get<std::string>().find("worker rank 2 lost") != std::string::npos);
    }
  BOOST_TEST(retried == 1u, out);
  BOOST_TEST(out.find("worker rank=2 trials=") != std::string::npos, out);
  BOOST_TEST(out.find("lost=1") != std::string::npos, out);
}

BOOST_AUTO_TEST_CASE(rank_0_killed_then_resume_repeats_no_finished_trial) {
  Setup& s = setup();
  const std::string w = s.d / "resume";
  const std::string cmd =
      s.tune + "--max-epochs 40 --max-trials 5 --worker-timeout 3 --work-dir " + w;
  s.start(s.mpirun + cmd + " --backend mpi", "first");
  BOOST_TEST_REQUIRE(wait_until([&] {
    return fs::exists(w + "/trials.jsonl") && count_status(w + "/trials.jsonl", "completed") >= 1;
  }));
  const pid_t leader = rank_pid(w, 0);
  BOOST_TEST_REQUIRE(leader > 0);
  BOOST_TEST_REQUIRE(kill(leader, SIGKILL) == 0);
  s.wait_for("first"); // the workers notice and stop
  const auto before = completed(trial_log(w + "/trials.jsonl"));
  BOOST_TEST_REQUIRE(before.size() >= 1u);
  BOOST_TEST_REQUIRE(before.size() < 5u, "the search ended before rank 0 was killed");

  auto again = run("sh -c '" + s.mpirun + cmd + " --backend mpi --resume'");
  BOOST_TEST_REQUIRE(again.status == 0, again.output);
  const auto after = completed(trial_log(w + "/trials.jsonl")); // checks: none ran twice
  BOOST_TEST(after.size() == 5u, again.output);
  for (const auto& [config, objective] : before) BOOST_TEST(after.at(config) == objective);
  std::size_t on_record = 0;
  for (auto at = again.output.find("on record ("); at != std::string::npos;
       at = again.output.find("on record (", at + 1))
    ++on_record;
  BOOST_TEST(on_record == before.size(), again.output);
}

BOOST_AUTO_TEST_SUITE_END()
