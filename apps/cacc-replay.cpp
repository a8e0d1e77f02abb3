// cacc-replay: feed a torque log through the streaming classifier tick by tick, as fast as
// possible or paced at 1 kHz, and report latency, allocations and detection as key=value lines.
//   cacc-replay --log LOG.h5 [--model M.h5] [--realtime]
#include "cacc/realtime/counting_allocator.hpp" // this program's operator new counts

#include "cacc/data/windows.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/models/thesis.hpp"
#include "cacc/realtime/stream.hpp"
#include "common/default_model.hpp"
#include "common/log_options.hpp"

#include <CLI/CLI.hpp>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <type_traits>
#include <vector>

using namespace cacc;

namespace {

constexpr int J = 7;

struct Run {
  std::vector<float> latency_us;   ///< per tick
  std::vector<std::uint8_t> state; ///< debounced arm state per tick
  std::vector<std::int8_t> cls;    ///< class of the window classified on the tick (-1: none)
  std::vector<std::uint8_t> joint; ///< which joint was classified
  long allocations = 0, deadline_misses = 0;
};

std::int64_t ns(const timespec& t) { return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec; }

template <class Repr>
Run replay(const io::TorqueLog& log, const Weights& w, const rt::StreamConfig& cfg, bool paced) {
  using Clf = rt::StreamingClassifier<models::ThesisNet, Repr, J>;
  auto clf = std::make_unique<Clf>(w, cfg);
  const std::size_t n = log.samples();
  Run r;
  r.latency_us.assign(n, 0.0f);
  r.state.assign(n, 0);
  r.cls.assign(n, -1);
  r.joint.assign(n, 0);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  long misses = 0;
  rt::start_counting_allocations();
  for (std::size_t i = 0; i < n; ++i) {
    if (paced) {
      next.tv_nsec += 1'000'000;
      if (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    timespec a{}, b{};
    clock_gettime(CLOCK_MONOTONIC, &a);
    const auto t = clf->push(std::span<const double, J>(log.tau.data() + i * J, J));
    clock_gettime(CLOCK_MONOTONIC, &b);
    const std::int64_t took = ns(b) - ns(a);
    r.latency_us[i] = float(double(took) / 1e3);
    // Paced: the tick must end before the next one starts; unpaced: within the 1 ms budget.
    misses += paced ? ns(b) > ns(next) + 1'000'000 : took > 1'000'000;
    r.state[i] = std::uint8_t(t.state);
    if (t.classified_joint >= 0) {
      r.cls[i] = std::int8_t(clf->joint_class(t.classified_joint));
      r.joint[i] = std::uint8_t(t.classified_joint);
    }
  }
  r.allocations = rt::stop_counting_allocations();
  r.deadline_misses = misses;
  return r;
}

double quantile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return double(v[std::min(v.size() - 1, std::size_t(q * double(v.size())))]);
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-replay: run a torque log through the real-time streaming classifier (one "
               "joint classified per 1 ms tick, round robin, debounced arm state) and report "
               "tick latency, allocations and collision detection as key=value lines"};
  std::string log_path, model;
  bool paced = false;
  rt::StreamConfig cfg;
  apps::LogFlags log_flags;
  app.add_option("--log", log_path, "torque log (docs/log-format.md)")->required();
  app.add_option("--model", model, "model file (default: the shipped model)");
  app.add_flag("--realtime", paced, "pace the ticks at 1 kHz (absolute deadlines)");
  std::optional<std::int64_t> start_ms, end_ms;
  app.add_option("--start", start_ms, "replay from this time_ms on (default: the start)");
  app.add_option("--end", end_ms, "replay up to this time_ms, exclusive (default: the end)");
  app.add_option("--confirm-contact", cfg.confirm[1],
                 "consecutive windows of one joint that confirm a contact")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--confirm-collision", cfg.confirm[2],
                 "consecutive windows of one joint that confirm a collision")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--collision-probability", cfg.collision_probability,
                 "call a window Collision only from this probability on (0: argmax)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--hold-ms", cfg.hold_ticks, "how long a confirmed state is held")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  log_flags.add(app);
  CLI11_PARSE(app, argc, argv);
  try {
    if (model.empty()) model = apps::default_model();
    const io::Model m = io::load_model(model, models::ThesisNet::topology());
    const auto& md = m.info.metadata;
    const std::string rep = dsp::representation_of(md);
    cfg.preprocess = dsp::preprocess_of(md);
    const data::WindowSpec spec = data::window_spec_of(md);
    io::TorqueLog log = log_flags.read(log_path);
    if (start_ms || end_ms) { // keep [start, end): the loop sees only what it replays
      const std::size_t a = start_ms ? log.index_at(*start_ms) : 0,
                        b = end_ms ? log.index_at(*end_ms) : log.samples();
      if (b <= a) throw Error("--start/--end select no sample of " + log_path);
      const std::size_t Jl = log.joints();
      auto cut = [&](auto& v, std::size_t per) {
        if (!v.empty())
          v = std::vector<typename std::decay_t<decltype(v)>::value_type>(
              v.begin() + std::ptrdiff_t(a * per), v.begin() + std::ptrdiff_t(b * per));
      };
      cut(log.tau, Jl), cut(log.q, Jl), cut(log.qd, Jl), cut(log.time_ms, 1), cut(log.label, 1);
    }
    if (log.joints() != J)
      throw Error(log_path + ": " + std::to_string(log.joints()) +
                  " joints; the streaming classifier is compiled for " + std::to_string(J));
    Run r;
    if (rep == "thesis")
      r = replay<dsp::repr::Thesis>(log, m.weights, cfg, paced);
    else if (rep == "fixed_db")
      r = replay<dsp::repr::FixedDb>(log, m.weights, cfg, paced);
    else
      throw Error(model + ": representation '" + rep +
                  "' is not compiled into cacc-replay (thesis, fixed_db)");

    const std::size_t n = log.samples();
    std::printf("log=%s model=%s ticks=%zu representation=%s window_lead=%d mode=%s\n",
                log_path.c_str(), model.c_str(), n, rep.c_str(), spec.lead,
                paced ? "realtime" : "fast");
    std::printf("tick_latency_us p50=%.1f p99=%.1f p99.9=%.1f max=%.1f\n",
                quantile(r.latency_us, 0.5), quantile(r.latency_us, 0.99),
                quantile(r.latency_us, 0.999), quantile(r.latency_us, 1.0));
    std::printf("deadline_misses=%ld\n", r.deadline_misses);
    std::printf("heap_allocations_in_loop=%ld\n", r.allocations);

    // Window accuracy: each classification against the label of its window's decision point.
    std::size_t ok = 0, windows = 0;
    const bool labelled = !log.label.empty();
    for (std::size_t i = 0; i < n && labelled; ++i) {
      if (r.cls[i] < 0) continue;
      const std::size_t point = i + 1 - std::size_t(spec.length) + std::size_t(spec.lead);
      const int y = log.label[point] > 2 ? 2 : log.label[point];
      ok += r.cls[i] == y, ++windows;
    }
    // Detection: from each labelled collision onset to the first tick in Collision state (within
    // the collision plus 200 ms); alarms: Collision states that begin away from any collision.
    std::vector<float> delays;
    std::size_t collisions = 0, alarms = 0;
    std::vector<std::uint8_t> near(n, 0); // ticks where a Collision state is explained
    for (std::size_t i = 0; i < n && labelled; ++i) {
      if (!(log.label[i] & 2) || (i > 0 && (log.label[i - 1] & 2))) continue;
      ++collisions;
      std::size_t e = i;
      while (e < n && (log.label[e] & 2)) ++e;
      const std::size_t until = std::min(n, e + 200);
      for (std::size_t k = i; k < until; ++k)
        if (r.state[k] == 2) {
          delays.push_back(float(log.time_ms[k] - log.time_ms[i]));
          break;
        }
      for (std::size_t k = i; k < std::min(n, until + std::size_t(cfg.hold_ticks)); ++k)
        near[k] = 1;
    }
    for (std::size_t i = 1; i < n; ++i)
      alarms += r.state[i] == 2 && r.state[i - 1] != 2 && !near[i];
    const double minutes = double(log.time_ms.back() - log.time_ms.front() + 1) / 60000.0;
    if (labelled) {
      if (delays.empty())
        std::printf("detection_delay_ms median=nan p95=nan\n");
      else
        std::printf("detection_delay_ms median=%.1f p95=%.1f\n", quantile(delays, 0.5),
                    quantile(delays, 0.95));
      std::printf("collision_recall=%.4f\n",
                  collisions ? double(delays.size()) / double(collisions) : 1.0);
      std::printf("false_alarms_per_min=%.3f\n", double(alarms) / minutes);
      std::printf("window_accuracy=%.4f\n", windows ? double(ok) / double(windows) : 0.0);
    } else {
      std::printf("labels=none\n");
    }
  } catch (const std::exception& e) {
    std::cerr << "cacc-replay: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
