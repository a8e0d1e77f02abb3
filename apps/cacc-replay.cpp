// cacc-replay: feed a torque log through the streaming classifier tick by tick, as fast as
// possible or paced at its rate, and report latency, allocations and detection as key=value lines.
//   cacc-replay --log LOG.h5 [--model M.h5] [--realtime [--rt-priority N] [--cpu K]]
#include "cacc/baseline/observer_loop.hpp"
#include "cacc/data/predict.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/realtime/operating_point.hpp"
#include "cacc/realtime/stream.hpp"
#include "cacc/realtime/thread.hpp"
#include "cacc/registry/loops.hpp"
#include "common/default_model.hpp"
#include "common/flags.hpp"
#include "common/json_report.hpp"
#include "common/log_options.hpp"
#include "common/loop_messages.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <vector>

using namespace cacc;

namespace {} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-replay: run a torque log through the real-time streaming classifier (one "
               "joint classified per 1 ms tick round robin, or every joint every tick with a "
               "profile network; debounced arm state) and report tick latency, allocations and "
               "collision detection as key=value lines"};
  std::string log_path, model;
  bool paced = false;
  rt::OperatingPoint flag_point; // the operating-point flags' values
  apps::LogFlags log_flags;
  std::vector<std::string> logs;
  auto* one_log = app.add_option("--log", log_path, "torque log (docs/log-format.md)");
  app.add_option("--logs", logs,
                 "score several labelled logs: a line a log, then the pooled recall, false "
                 "alarms a minute and delay (median, p95 over every collision found)")
      ->excludes(one_log);
  app.add_option("--model", model, "model file (default: the shipped model)");
  auto* realtime =
      app.add_flag("--realtime", paced,
                   "pace the ticks at the log's rate (1 kHz: every 1 ms; absolute deadlines)");
  rt::RealtimeSetup rts;
  app.add_option("--rt-priority", rts.priority,
                 "with --realtime: lock memory and run the loop at this SCHED_FIFO priority "
                 "(1-99; needs root, CAP_SYS_NICE or an rtprio limit; docs/realtime.md)")
      ->check(apps::integer_range(1, 99))
      ->needs(realtime);
  app.add_option("--cpu", rts.cpu, "with --realtime: pin the loop to this CPU")
      ->check(apps::integer_range(0, CPU_SETSIZE - 1))
      ->needs(realtime);
  std::string schedule;
  app.add_option("--schedule", schedule,
                 "round-robin (one joint per tick; ThesisNet) | all-joints (every joint every "
                 "tick; a profile network's default) | whole-arm (one window of all joints every "
                 "tick; ProfileArmNet, ProfileArmDetrendNet)")
      ->check(CLI::IsMember({"round-robin", "all-joints", "whole-arm"}));
  std::optional<std::int64_t> start_ms, end_ms;
  app.add_option("--start", start_ms, "replay from this time_ms on (default: the start)");
  app.add_option("--end", end_ms, "replay up to this time_ms, exclusive (default: the end)");
  // The four operating-point flags override what the model records (operating_point), and
  // the model what the loop does by default.
  auto* confirm_contact =
      app.add_option(
             "--confirm-contact", flag_point.confirm_contact,
             "consecutive windows of one joint that confirm a contact (default: the model's)")
          ->check(apps::integer_range(1, 100000))
          ->capture_default_str();
  auto* confirm_collision =
      app.add_option("--confirm-collision", flag_point.confirm_collision,
                     "consecutive windows of one joint that confirm a collision (default: the "
                     "model's)")
          ->check(apps::integer_range(1, 100000))
          ->capture_default_str();
  auto* collision_probability =
      app.add_option("--collision-probability", flag_point.collision_probability,
                     "call a window Collision only from this probability on (0: argmax; default: "
                     "the model's)")
          ->check(apps::real_range(0, 1))
          ->capture_default_str();
  auto* hold = app.add_option("--hold-ms", flag_point.hold_ms,
                              "how long a confirmed state is held (default: the model's)")
                   ->check(apps::integer_range(0, 100000000))
                   ->capture_default_str();
  std::int64_t stuck_ms = rt::default_stuck_ms;
  app.add_option("--stuck-ms", stuck_ms,
                 "a joint repeating one torque value bit for bit this long is a stuck sensor, "
                 "reported as a sensor fault (0: never)")
      ->check(apps::integer_range(0, 1000000000))
      ->capture_default_str();
  std::int64_t merge_gap_ms = 0;
  apps::merge_gap_flag(app, merge_gap_ms);
  std::vector<std::string> baseline_logs;
  app.add_option("--baseline-train-logs", baseline_logs,
                 "fit the observer threshold baseline on these labelled logs and report its "
                 "detection beside the network's (baseline_* lines)");
  std::string trace;
  app.add_option(
      "--trace", trace,
      "write every tick as CSV: time_ms;label;state;joint;class;p_collision[;baseline_state]");
  bool json = false;
  app.add_flag(
      "--json", json,
      "print the results as one JSON object instead of key=value lines (docs/realtime.md)");
  log_flags.add(app);
  app.footer("Example:\n  cacc-replay --log LOG.h5 --baseline-train-logs a.h5 b.h5");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    if (model.empty()) model = apps::default_model();
    if (log_path.empty() && logs.empty()) throw Error("--log or --logs is required");
    const registry::ModelLoop loop = registry::loop_for(model, schedule);
    const std::string& net = loop.net;
    const std::string& rep = loop.recipe.representation;
    // The operating point the model records (else the defaults), each flag given overriding
    // its part; the loop ticks at the model's rate (a window of its samples, the hold in ticks).
    const bool recorded = loop.recipe.operating_point.has_value();
    OperatingPointOverride flags;
    if (confirm_contact->count()) flags.confirm_contact = flag_point.confirm_contact;
    if (confirm_collision->count()) flags.confirm_collision = flag_point.confirm_collision;
    if (collision_probability->count())
      flags.collision_probability = flag_point.collision_probability;
    if (hold->count()) flags.hold_ms = flag_point.hold_ms;
    const ModelRecipe recipe = with_operating_point(loop.recipe, flags, "the flags");
    const rt::OperatingPoint used = recipe.operating_point.value_or(rt::OperatingPoint{});
    const data::WindowSpec& spec = recipe.window;
    rt::StreamConfig cfg = rt::stream_config(recipe);
    cfg.stuck_ticks = stuck_ms / spec.period_ms;
    log_flags.for_loop = true; // --hold-nan: the loop holds them and reports sensor faults
    if (!logs.empty()) {       // pooled over the logs
      const auto s = registry::score_logs(
          loop, cfg, logs,
          [&](const std::string& p) {
            return loop.joints_of(log_flags.read(p, spec.rate_hz(), "the model's"), p);
          },
          merge_gap_ms);
      if (!json)
        std::printf("model=%s network=%s operating_point=%s source=%s\n%s", model.c_str(),
                    net.c_str(), rt::to_string(used).c_str(), recorded ? "model" : "default",
                    apps::pooled_lines(s).c_str());
      else
        std::fputs(apps::pooled_json(s, model, net).c_str(), stdout);
      return 0;
    }
    // [start, end) only: the loop sees only what it replays, and only that is read into memory.
    log_flags.options.start_ms = start_ms, log_flags.options.end_ms = end_ms;
    io::TorqueLog log =
        loop.joints_of(log_flags.read(log_path, spec.rate_hz(), "the model's"), log_path);
    log_flags.for_loop = false;
    log_flags.options.start_ms = log_flags.options.end_ms = std::nullopt; // (the baseline's logs)
    log.label = eval::merge_collision_gaps(log.label, log.time_ms, merge_gap_ms);
    // Shorter than one window, no tick is ever classified and every rate is vacuous (a 50-sample
    // log reported collision_recall=1).
    if (log.samples() < std::size_t(spec.length))
      throw Error(log_path + ": " + std::to_string(log.samples()) +
                  " samples replayed, fewer than one window of " + std::to_string(spec.length) +
                  ": nothing would be classified");
    if (!trace.empty()) {
      io::check_writable(trace);
      io::check_not_input(trace, "--trace", {log_path, model});
    }
    // The baseline is fitted before the replay, so that a bad training log fails at once.
    struct Baseline {
      baseline::ObserverThreshold fit;
      bool time_varying;
    };
    std::optional<Baseline> fitted;
    if (!baseline_logs.empty()) {
      std::vector<io::TorqueLog> train;
      for (const auto& p : baseline_logs)
        train.push_back(loop.joints_of(log_flags.read(p, spec.rate_hz(), "the model's"), p));
      const bool tv = std::all_of(train.begin(), train.end(),
                                  [](const io::TorqueLog& l) { return !l.qd.empty(); }) &&
                      !log.qd.empty();
      fitted = Baseline{baseline::ObserverThreshold::fit(train, tv, spec), tv};
    }
    // The loop's thread made real-time last, when everything is loaded and checked.
    const bool rt_used = rts.priority || rts.cpu >= 0;
    if (rt_used) {
      if (rts.priority == 0) rts.lock_memory = false; // --cpu alone: pinned, nothing else
      if (const auto applied = rt::apply_realtime(rts); !applied)
        throw Error((rts.priority ? "--rt-priority " + std::to_string(rts.priority)
                                  : "--cpu " + std::to_string(rts.cpu)) +
                    ": " + applied.message());
    }
    const registry::LoopRun r = loop.run(log, loop.members, cfg, paced);
    if (rts.priority) rt::leave_realtime(); // what follows is no control loop
    if (r.fault_ticks)
      std::fprintf(stderr,
                   "cacc-replay: warning: %s: %ld of %zu ticks had a faulty sensor (NaN or Inf, or "
                   "stuck) in a window: reported as a sensor fault (state 255), not as a class\n",
                   log_path.c_str(), r.fault_ticks, log.samples());

    const std::size_t n = log.samples();
    const auto lat = [&](double q) {
      return r.latency_us.empty() ? 0.0 : eval::quantile(r.latency_us, q);
    };
    const bool flagged = flags.any();
    const char* source = recorded  ? (flagged ? "model+flags" : "model")
                         : flagged ? "flags"
                                   : "default";
    // Window accuracy: each classification against the label of its window's decision point.
    const bool labelled = !log.label.empty();
    const double acc = rt::window_accuracy(r, log.label, spec, log.joints()),
                 window_accuracy = std::isnan(acc) ? 0.0 : acc;
    std::optional<eval::Detection> det, base_det;
    std::string method;
    std::vector<std::uint8_t> base_state;
    if (labelled) {
      const auto rules = rt::detection_rules(spec.period_ms, cfg.hold_ticks);
      det = eval::detect(log.time_ms, log.label, r.state, rules);
      if (fitted) {
        method = std::string("observer_") + (fitted->time_varying ? "time_varying" : "constant");
        base_state = baseline::observer_states(log, fitted->fit, spec, cfg);
        base_det = eval::detect(log.time_ms, log.label, base_state, rules);
      }
    }
    if (json) {
      apps::JsonReport jr;
      jr.put("/log", log_path), jr.put("/model", model), jr.put("/network", net);
      jr.put("/ticks", n), jr.put("/representation", rep), jr.put("/window_lead", spec.lead_ms());
      jr.put("/mode", paced ? "realtime" : "fast"), jr.put("/schedule", loop.schedule);
      if (rt_used) {
        jr.put("/realtime/policy", rts.priority ? "SCHED_FIFO" : "unchanged");
        jr.put("/realtime/priority", rts.priority), jr.put("/realtime/cpu", rts.cpu);
        jr.put("/realtime/memory_locked", rts.priority != 0);
      }
      apps::put_operating_point(jr, "/operating_point", used);
      jr.put("/operating_point_source", source);
      apps::put_latency(jr, "/tick_latency_us", r.latency_us);
      jr.put("/deadline_misses", r.deadline_misses);
      jr.put("/heap_allocations_in_loop", r.allocations);
      jr.put("/sensor_fault_ticks", r.fault_ticks);
      jr.put("/labels", labelled);
      if (det) {
        apps::put_detection(jr, "/detection", *det);
        jr.put("/window_accuracy", window_accuracy);
      }
      if (base_det) {
        apps::put_detection(jr, "/baseline", *base_det);
        jr.put("/baseline/method", method);
      }
      std::fputs(jr.dump().c_str(), stdout);
    } else {
      std::printf("log=%s model=%s network=%s ticks=%zu representation=%s window_lead=%d "
                  "mode=%s schedule=%s\n",
                  log_path.c_str(), model.c_str(), net.c_str(), n, rep.c_str(), spec.lead_ms(),
                  paced ? "realtime" : "fast", loop.schedule.c_str());
      if (rt_used)
        std::printf("realtime policy=%s priority=%d cpu=%d memory_locked=%d\n",
                    rts.priority ? "SCHED_FIFO" : "unchanged", rts.priority, rts.cpu,
                    int(rts.priority != 0));
      std::printf("operating_point=%s source=%s\n", rt::to_string(used).c_str(), source);
      std::printf("tick_latency_us p50=%.1f p99=%.1f p99.9=%.1f max=%.1f\n", lat(0.5), lat(0.99),
                  lat(0.999), lat(1.0));
      std::printf("deadline_misses=%ld\n", r.deadline_misses);
      std::printf("heap_allocations_in_loop=%ld\n", r.allocations);
      std::fputs(apps::fault_line(r, log).c_str(), stdout);
      if (det) {
        // The rates, and what they are of (for pooling several logs).
        std::fputs(apps::detection_lines(*det).c_str(), stdout);
        std::printf("window_accuracy=%.4f\n", window_accuracy);
        if (base_det)
          std::fputs(
              apps::detection_lines(*base_det, "baseline_", " method=" + method, false).c_str(),
              stdout);
      } else {
        std::printf("labels=none\n");
      }
    }
    if (!trace.empty()) data::write_loop_trace(trace, log, r, log.joints(), base_state);
  } catch (const std::exception& e) {
    std::cerr << "cacc-replay: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
