// cacc-baseline: the robotics state of the art (observer residual with a constant or a
// time-varying threshold, magnitude bands for contact against collision) side by side with a CNN
// model, on labelled torque logs it was not fitted on: per-window accuracy, collision detection
// delay and false alarms.
//   cacc-baseline --train-logs a.h5 b.h5 --test-logs c.h5 [--model M.h5] [--out DIR]
#include "cacc/baseline/observer_threshold.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/registry/networks.hpp"
#include "cacc/train/metrics.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>

using namespace cacc;

namespace {

/// A classifier of the window of column col centred on ms.
using Method = std::function<int(const io::TorqueLog&, std::size_t col, std::int64_t ms)>;

struct Score {
  std::string name;
  std::vector<std::uint8_t> truth, pred;
  std::vector<double> delays; ///< ms, detected collisions
  std::size_t collisions = 0;
};

Score score(const std::string& name, const Method& m, const std::vector<io::TorqueLog>& logs,
            int stride, const data::WindowSpec& spec) {
  const int tail = spec.tail_ms() + spec.period_ms; // ms from a decision point to its window's end
  Score s{name, {}, {}, {}, 0};
  for (const auto& l : logs) {
    const auto [lo, hi] = data::window_range(l, spec);
    for (std::size_t col = 0; col < l.joints(); ++col)
      for (std::int64_t ms = lo; ms <= hi; ms += stride) {
        const int y = l.label[l.index_at(ms)] & 3, p = m(l, col, ms);
        s.truth.push_back(std::uint8_t(y == 3 ? 2 : y));
        s.pred.push_back(std::uint8_t(p));
      }
    // Arm level: a collision is detected when any joint's window calls it, at any sample.
    const auto episodes = eval::collision_episodes(l.label);
    for (const eval::WindowHit& h :
         eval::window_detections(episodes, l.time_ms, spec.period_ms, tail,
                                 {lo, hi, spec.period_ms}, [&](std::int64_t ms) {
                                   for (std::size_t col = 0; col < l.joints(); ++col)
                                     if (m(l, col, ms) == 2) return true;
                                   return false;
                                 })) {
      ++s.collisions;
      if (h.window_ms) s.delays.push_back(double(h.delay_ms()));
    }
  }
  return s;
}

std::string row(const Score& s) {
  const train::Confusion cm(3, s.truth.data(), s.pred.data(), s.truth.size());
  std::vector<double> d = s.delays;
  std::sort(d.begin(), d.end());
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-30s %8.4f %8.4f %9zu/%-3zu %9s %9s %10.4f", s.name.c_str(),
                cm.accuracy(), (cm.recall(0) + cm.recall(1) + cm.recall(2)) / 3, s.delays.size(),
                s.collisions, d.empty() ? "-" : std::to_string(int(d[d.size() / 2])).c_str(),
                d.empty() ? "-" : std::to_string(int(d.back())).c_str(),
                eval::quiet_window_alarm_rate(s.truth, s.pred));
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-baseline: observer-residual thresholds (constant and time-varying, fitted on "
               "training logs) against a CNN model on test logs: per-window accuracy, collision "
               "detection delay, false alarms"};
  std::vector<std::string> train_logs, test_logs;
  std::string model, out = "baseline";
  int stride = 10;
  std::optional<int> lead;
  apps::LogFlags log_flags;
  app.add_option("--train-logs", train_logs, "labelled logs to fit the thresholds on")->required();
  app.add_option("--test-logs", test_logs, "labelled logs to score on")->required();
  app.add_option("--model", model, "also score this CNN model (cacc-train)");
  app.add_option("--stride", stride, "ms between scored decision points")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--lead", lead,
                 "ms of each 100 ms window before its decision point (default: "
                 "the model's; without one 50, centred)")
      ->check(CLI::Range(0, 99));
  app.add_option("--out", out, "directory for report.txt")->capture_default_str();
  log_flags.add(app);
  app.footer("Example:\n  cacc-baseline --train-logs a.h5 b.h5 --test-logs c.h5 --model M.h5");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    // One window for every method: the model's (its rate and lead), or --lead at 1 kHz.
    std::optional<registry::LoadedNetwork> net;
    if (!model.empty()) net = registry::load_network(model);
    data::WindowSpec spec = net ? net->recipe.window : data::WindowSpec{};
    if (lead) spec = data::window_spec_at(spec.rate_hz(), *lead, "--lead");
    const std::string whose = net ? "the model's" : "";
    std::vector<io::TorqueLog> train, test;
    for (const auto& p : train_logs) train.push_back(log_flags.read(p, spec.rate_hz(), whose));
    for (const auto& p : test_logs) test.push_back(log_flags.read(p, spec.rate_hz(), whose));
    for (const auto* set : {&train, &test})
      for (std::size_t k = 0; k < set->size(); ++k)
        if ((*set)[k].label.empty() || (*set)[k].joints() != train.front().joints())
          throw Error((set == &train ? train_logs : test_logs)[k] +
                      ": needs /label and the joints of the first training log");

    std::vector<Score> scores;
    const auto constant = baseline::ObserverThreshold::fit(train, false, spec);
    scores.push_back(score(
        "observer, constant threshold",
        [&](const io::TorqueLog& l, std::size_t c, std::int64_t ms) {
          return constant.classify(l, c, ms, spec);
        },
        test, stride, spec));
    const bool have_qd =
        std::all_of(train.begin(), train.end(), [](const auto& l) { return !l.qd.empty(); }) &&
        std::all_of(test.begin(), test.end(), [](const auto& l) { return !l.qd.empty(); });
    if (have_qd) {
      const auto varying = baseline::ObserverThreshold::fit(train, true, spec);
      scores.push_back(score(
          "observer, time-varying thr.",
          [&](const io::TorqueLog& l, std::size_t c, std::int64_t ms) {
            return varying.classify(l, c, ms, spec);
          },
          test, stride, spec));
    } else {
      std::cerr << "cacc-baseline: no /qd in the logs: the time-varying threshold is left out\n";
    }
    if (net) {
      auto tensor = dsp::make_window_tensor(net->recipe.representation, net->recipe.preprocess);
      if (tensor->elems() != net->net->input_shape().size())
        throw Error(model + ": its representation does not fit its network");
      std::vector<double> buf(100);
      std::vector<float> x(tensor->elems()), p(net->net->output_size());
      scores.push_back(score(
          "CNN " + std::filesystem::path(model).filename().string(),
          [&](const io::TorqueLog& l, std::size_t c, std::int64_t ms) {
            data::window_at(l, c, ms, spec, buf);
            tensor->compute(buf, x.data());
            net->net->forward_batch(x, p);
            const int k = int(std::max_element(p.begin(), p.end()) - p.begin());
            return k > 2 ? 2 : k;
          },
          test, stride, spec));
    }
    std::ostringstream os;
    os << "cacc-baseline: fitted on " << train.size() << " logs, scored on " << test.size()
       << " logs, every joint, a window every " << stride << " ms, " << spec.lead_ms()
       << " ms of it before its decision point\n";
    char head[256];
    std::snprintf(head, sizeof head, "%-30s %8s %8s %13s %9s %9s %10s\n", "method", "accuracy",
                  "macro-R", "collisions", "delay p50", "delay max", "false alarm");
    os << head;
    for (const auto& s : scores) os << row(s) << "\n";
    os << "(accuracy and macro recall per window; collisions detected at arm level, delay in ms "
          "from onset to the end of the first window called Collision; false alarm: share of "
          "non-collision windows called Collision)\n";
    std::filesystem::create_directories(out);
    io::write_text_atomically(out + "/report.txt", [&](std::ostream& f) { f << os.str(); });
    std::cout << os.str() << "wrote " << out << "/report.txt\n";
  } catch (const std::exception& e) {
    std::cerr << "cacc-baseline: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
