// cacc-calibrate: choose the real-time loop's operating point for a model on labelled logs it was
// not trained on, and write it into the model (docs/realtime.md). Each log runs once through the
// loop cacc-replay runs; every candidate (Collision probability x confirmations) is replayed from
// that record and scored with the detection rules cacc-replay reports; the candidate with the
// highest recall that meets the limits wins.
//   cacc-calibrate --model M.h5 --logs val-*.h5 --out M2.h5 [--max-false-alarms-per-min 0.5]
//                  [--max-delay-ms MS] [--plot M2.calibration.png]
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/plot/sweep.hpp"
#include "cacc/registry/calibrate.hpp"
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
#include <optional>
#include <vector>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-calibrate: choose the real-time loop's operating point (Collision "
               "probability, confirmations) for a model on labelled logs it was not trained on, "
               "and write it into a copy of the model"};
  std::string model, out, plot;
  std::vector<std::string> logs;
  double max_fa = 0.5;
  std::optional<double> max_delay;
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
                 "median delay from a collision's onset to the Collision state, at most "
                 "(default: it follows the data: the shortest median delay within 0.02 of the "
                 "best recall under the false alarm limit)")
      ->check(apps::real_range(0, 1e6));
  app.add_option("--hold-ms", hold_ms,
                 "how long a confirmed state is held (default: the model's, else 100)")
      ->check(apps::integer_range(0, 100000000));
  app.add_option("--plot", plot, "recall against false alarms a minute (default: OUT.png)");
  std::int64_t merge_gap_ms = 0;
  apps::merge_gap_flag(app, merge_gap_ms);
  std::optional<std::int64_t> start_ms, end_ms;
  app.add_option("--start", start_ms,
                 "calibrate on each log from this time_ms on (default: the start); only the "
                 "slice is read");
  app.add_option("--end", end_ms, "... up to this time_ms, exclusive (default: the end)");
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
    const rt::OperatingPoint recorded = loop.recipe.operating_point.value_or(rt::OperatingPoint{});
    rt::OperatingPoint base = recorded;
    if (hold_ms >= 0) base.hold_ms = hold_ms;
    std::vector<io::TorqueLog> read;
    log_flags.for_loop = true; // --hold-nan: the loop holds them and reports sensor faults
    // [start, end) of each log only: only that is read into memory (a 1-hour log's minute).
    log_flags.options.start_ms = start_ms, log_flags.options.end_ms = end_ms;
    for (const auto& p : logs) {
      read.push_back(loop.joints_of(log_flags.read(p, loop.spec().rate_hz(), "the model's"), p));
      loop.check_labelled(read.back(), p, "calibration");
      read.back().label =
          eval::merge_collision_gaps(read.back().label, read.back().time_ms, merge_gap_ms);
    }
    const registry::Calibration cal = registry::calibrate(loop, read, base, max_fa, max_delay);
    for (std::size_t i = 0; i < read.size(); ++i)
      if (cal.fault_ticks[i])
        std::fprintf(stderr,
                     "cacc-calibrate: warning: %s: %ld of %zu ticks classified over held values "
                     "of a faulty sensor (NaN or Inf)\n",
                     logs[i].c_str(), cal.fault_ticks[i], read[i].samples());
    const auto& rows = cal.rows;
    const auto& chosen = cal.chosen;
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
                  apps::detail::number_text(max_fa) +
                  (max_delay ? " and --max-delay-ms " + apps::detail::number_text(*max_delay)
                             : std::string(" and finds a collision")) +
                  " on these logs (table above, " + plot + ")");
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
