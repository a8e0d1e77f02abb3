// cacc-calibrate: choose the real-time loop's operating point for a model on labelled logs it was
// not trained on, and write it into the model (docs/realtime.md). Each log runs once through the
// loop cacc-replay runs; every candidate (Collision probability x confirmations) is replayed from
// that record and scored with the detection rules cacc-replay reports; the candidate with the
// highest recall that meets the limits wins.
//   cacc-calibrate --model M.h5 --logs val-*.h5 --out M2.h5 [--max-false-alarms-per-min 0.5]
//                  [--max-delay-ms 20] [--plot M2.calibration.png]
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/plot/sweep.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/registry/loops.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"
#include "common/loop_messages.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

using namespace cacc;

namespace {

// Thresholds close to 1 matter: a well-trained softmax puts most collisions above 0.99.
constexpr float thresholds[] = {0.0f,  0.5f,  0.6f,  0.7f,   0.8f,   0.9f,
                                0.95f, 0.98f, 0.99f, 0.995f, 0.998f, 0.999f};
constexpr int confirmations[] = {1, 2, 3, 5, 8, 12, 16, 24};

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-calibrate: choose the real-time loop's operating point (Collision "
               "probability, confirmations) for a model on labelled logs it was not trained on, "
               "and write it into a copy of the model"};
  std::string model, out, plot;
  std::vector<std::string> logs;
  double max_fa = 0.5, max_delay = 20;
  int hold_ms = -1;
  apps::LogFlags log_flags;
  app.add_option("--model", model, "model file (HDF5)")->required();
  app.add_option("--logs", logs, "labelled validation logs (docs/log-format.md)")->required();
  app.add_option("--out", out, "the model with its operating point")->required();
  app.add_option("--max-false-alarms-per-min", max_fa,
                 "false Collision alarms a minute at most (pooled over the logs)")
      ->check(apps::real_range(0, 1e6))
      ->capture_default_str();
  app.add_option("--max-delay-ms", max_delay,
                 "median delay from a collision's onset to the Collision state, at most")
      ->check(apps::real_range(0, 1e6))
      ->capture_default_str();
  app.add_option("--hold-ms", hold_ms,
                 "how long a confirmed state is held (default: the model's, else 100)")
      ->check(apps::integer_range(0, 100000000));
  app.add_option("--plot", plot, "recall against false alarms a minute (default: OUT.png)");
  std::int64_t merge_gap_ms = 0;
  apps::merge_gap_flag(app, merge_gap_ms);
  log_flags.add(app);
  app.footer("Example:\n  cacc-calibrate --model M.h5 --logs val-1.h5 val-2.h5 --out M2.h5 "
             "--max-false-alarms-per-min 0.5");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    if (plot.empty()) plot = std::filesystem::path(out).replace_extension(".png").string();
    io::check_writable(out);
    io::check_writable(plot);
    std::vector<std::string> inputs = logs;
    inputs.push_back(model);
    io::check_not_input(out, "--out", inputs);
    io::check_not_input(plot, "--plot", inputs);
    // The loop and schedule cacc-replay runs by default.
    const registry::ModelLoop loop = registry::loop_for(model);
    const io::Model& m = loop.model;
    const registry::LoopFn run = loop.run;
    // Plain argmax and the model's preprocessing: the candidates are replayed from the record.
    rt::StreamConfig cfg = loop.config();
    const rt::OperatingPoint recorded = loop.recipe.operating_point.value_or(rt::OperatingPoint{});
    rt::OperatingPoint base = recorded;
    if (hold_ms >= 0) base.hold_ms = hold_ms;
    cfg.collision_probability = 0;
    std::vector<io::TorqueLog> read;
    log_flags.for_loop = true; // --hold-nan: the loop holds them and reports sensor faults
    for (const auto& p : logs) {
      read.push_back(loop.joints_of(log_flags.read(p, loop.spec().rate_hz(), "the model's"), p));
      loop.check_labelled(read.back(), p, "calibration");
      read.back().label =
          eval::merge_collision_gaps(read.back().label, read.back().time_ms, merge_gap_ms);
    }
    std::vector<registry::LoopRun> runs;
    std::vector<rt::LoopTrace> traces;
    for (std::size_t i = 0; i < read.size(); ++i) {
      std::fprintf(stderr, "\r  replaying %zu/%zu logs", i + 1, read.size());
      runs.push_back(run(read[i], loop.members, cfg, false));
    }
    std::fprintf(stderr, "\n");
    for (std::size_t i = 0; i < read.size(); ++i)
      if (runs[i].fault_ticks)
        std::fprintf(stderr,
                     "cacc-calibrate: warning: %s: %ld of %zu ticks classified over held values "
                     "of a faulty sensor (NaN or Inf)\n",
                     logs[i].c_str(), runs[i].fault_ticks, read[i].samples());
    for (std::size_t i = 0; i < read.size(); ++i)
      traces.push_back({read[i].time_ms, read[i].label, runs[i].cls, runs[i].p_collision,
                        loop.spec().period_ms});
    const auto rows = rt::sweep<registry::loop_joints>(traces, thresholds, confirmations, base);
    if (rows.front().detection.collisions == 0)
      throw Error("the logs hold no labelled collision: nothing to calibrate on");
    const auto chosen = rt::choose(rows, max_fa, max_delay);
    std::printf("collision_probability;confirm_collision;recall;false_alarms_per_min;"
                "delay_median_ms;delay_p95_ms\n");
    for (const auto& r : rows)
      std::printf("%.3f;%d;%.4f;%.3f;%.1f;%.1f\n", double(r.point.collision_probability),
                  r.point.confirm_collision, r.detection.recall(),
                  r.detection.false_alarms_per_min(), r.detection.delay_median(),
                  r.detection.delay_p95());
    const auto& pooled = rows.front().detection;
    char title[160];
    std::snprintf(title, sizeof title, "%s: %zu logs, %zu collisions, %.1f minutes",
                  std::filesystem::path(model).filename().c_str(), logs.size(), pooled.collisions,
                  pooled.minutes);
    image::write_png(plot, plot::plot_sweep(rows, max_fa, chosen, title));
    if (!chosen)
      throw Error("no operating point meets --max-false-alarms-per-min " +
                  apps::detail::number_text(max_fa) + " and --max-delay-ms " +
                  apps::detail::number_text(max_delay) + " on these logs (table above, " + plot +
                  ")");
    const auto& best = rows[*chosen];
    ModelRecipe calibrated = loop.recipe;
    calibrated.operating_point = best.point;
    // every member of an ensemble
    io::save_model(out, loop.topology, m, with_recipe(m.info.metadata, calibrated));
    std::printf("operating_point=%s\n", rt::to_string(best.point).c_str());
    std::printf("collision_recall=%.4f false_alarms_per_min=%.3f delay_median_ms=%.1f "
                "collisions=%zu found=%zu false_alarms=%zu minutes=%.3f\n",
                best.detection.recall(), best.detection.false_alarms_per_min(),
                best.detection.delay_median(), best.detection.collisions, best.detection.found(),
                best.detection.alarms, best.detection.minutes);
    std::printf("wrote %s and %s\n", out.c_str(), plot.c_str());
  } catch (const std::exception& e) {
    std::cerr << "cacc-calibrate: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
