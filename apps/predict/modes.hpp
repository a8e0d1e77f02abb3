#pragma once
// cacc-predict's four modes (cacc-predict.cpp has its flags and picks one): images, a log's
// windows of one joint, a whole log through the real-time loop, preprocessed tensors. Each
// checks its input against the model, classifies through the library (cacc/data/predict.hpp,
// cacc/registry/), stages its outputs (predictions.csv, labelled images or timeline.png,
// events.csv, summary.txt) and reports them as text or --json (common/prediction_report.hpp).
#include "cacc/data/predict.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/preprocess.hpp"
#include "cacc/image/profile.hpp"
#include "cacc/io/tensor_file.hpp"
#include "cacc/plot/labelled_image.hpp"
#include "cacc/plot/log.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/registry/loops.hpp"
#include "cacc/registry/networks.hpp"
#include "cacc/sim/simulator.hpp"
#include "common/default_model.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"
#include "common/loop_messages.hpp"
#include "common/prediction_report.hpp"
#include "common/staging.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace cacc::apps::predict {

namespace fs = std::filesystem;

struct Common {
  registry::LoadedNetwork net;
  std::string model_path, out_dir, csv;
  bool json = false; ///< stdout: one JSON object of the results, nothing else
};

/// The report's common head, and the results on stdout: the JSON object, or the text and the
/// files written.
void finish(const Common& c, apps::JsonReport& j, const std::string& text,
            const std::vector<std::string>& wrote) {
  if (c.json) return (void)std::fputs(j.dump().c_str(), stdout);
  std::cout << "model: " << c.model_path << " (" << c.net.name << ")\n" << text << "wrote ";
  for (std::size_t i = 0; i < wrote.size(); ++i) std::cout << (i ? ", " : "") << wrote[i];
  std::cout << "\n";
}

// --- images -----------------------------------------------------------------------------------

int predict_images(Common& c, const std::string& input, const std::string& split) {
  const auto items = data::image_inputs(input, split, c.net.info.classes);
  const auto& pp = c.net.recipe.preprocess;
  const DynShape in = c.net.net->input_shape();
  // Images are the thesis's representation; a profile model reads each image's spectrum profile.
  const auto profile = data::image_reading(c.net.recipe, in, c.model_path);
  const std::size_t k = c.net.net->output_size();
  apps::Staging st(c.out_dir);
  std::vector<eval::Prediction> rows;
  std::vector<float> x(in.size());
  std::vector<double> us;
  const bool tty = ::isatty(2);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto& [path, truth] = items[i];
    eval::Prediction r{fs::path(path).filename().string(), std::vector<float>(k), truth};
    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat rgb = image::load_rgb(path);
    if (profile)
      image::image_profile(rgb, *profile, x.data(), path);
    else
      image::preprocess(rgb, pp, x);
    c.net.net->forward_batch(x, r.p);
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    // The image with its predicted label, as in the thesis's figure.
    const int b = r.predicted();
    char text[96];
    std::snprintf(text, sizeof text, "%s %.2f", c.net.info.classes[std::size_t(b)].c_str(),
                  double(r.p[std::size_t(b)]));
    image::write_png(st.path("images/" + r.name),
                     plot::labelled_image(rgb, text, truth >= 0 && truth != b));
    rows.push_back(std::move(r));
    if (tty && (i % 50 == 0 || i + 1 == items.size()))
      std::cerr << "\r  " << i + 1 << "/" << items.size() << " images" << std::flush;
  }
  if (tty) std::cerr << "\n";
  const std::string sum = apps::prediction_summary(rows, c.net.info.classes) +
                          "latency: " + apps::latency_text(us) + "\n";
  const std::string csv = c.csv.empty() ? st.path("predictions.csv") : c.csv;
  data::write_predictions_csv(csv, rows, c.net.info.classes);
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) { os << sum; });
  st.commit();
  apps::JsonReport j;
  j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/input", input);
  if (fs::is_regular_file(fs::path(input) / "labels.csv")) j.put("/split", split);
  apps::put_prediction_summary(j, rows, c.net.info.classes);
  apps::put_latency_ms(j, "/latency_ms", us);
  const std::string csv_out = c.csv.empty() ? st.final_path("predictions.csv") : c.csv;
  j.put("/outputs/images", st.final_path("images/"));
  j.put("/outputs/predictions_csv", csv_out);
  j.put("/outputs/summary", st.final_path("summary.txt"));
  finish(c, j, sum,
         {st.final_path("images/") + " (" + std::to_string(rows.size()) + " labelled images)",
          csv_out, st.final_path("summary.txt")});
  return 0;
}

// --- a torque log -----------------------------------------------------------------------------

struct LogRequest {
  std::optional<int> joint;
  std::optional<std::int64_t> start, end;
  int stride = 1;
};

/// Asks for a missing value on the terminal, as the thesis's main.py did; fails when stdin is not
/// a terminal.
std::int64_t ask(const std::string& flag, const std::string& question) {
  if (!::isatty(0)) throw Error(flag + " is missing (and stdin is not a terminal to ask on)");
  std::cout << question << ": " << std::flush;
  std::string line;
  if (!std::getline(std::cin, line)) throw Error(flag + ": no answer");
  std::int64_t v = 0;
  const auto r = std::from_chars(line.data(), line.data() + line.size(), v);
  if (r.ec != std::errc{} || r.ptr != line.data() + line.size())
    throw Error(flag + ": '" + line + "' is not a whole number");
  return v;
}

int predict_log(Common& c, const io::TorqueLog& log, const std::string& source, LogRequest q) {
  if (!q.joint) {
    std::string ids;
    for (int j : log.joint_ids) ids += (ids.empty() ? "" : " ") + std::to_string(j);
    q.joint = int(ask("--joint", "joint id (" + ids + ")"));
  }
  const std::size_t col = log.column(*q.joint);
  const data::WindowSpec& spec = c.net.recipe.window;
  data::check_rate(log, source, spec.rate_hz(), "the model's");
  const auto [first, last] = data::window_range(log, spec);
  if (!q.start)
    q.start = ask("--start", "start ms (windows exist for " + std::to_string(first) + ".." +
                                 std::to_string(last) + ")");
  if (!q.end) q.end = ask("--end", "end ms (exclusive)");
  const data::WindowRange range{*q.joint, *q.start, *q.end, q.stride};
  data::check_window_range(log, source, spec, range);
  auto tensor = data::joint_window_tensor(c.net.recipe, c.net.net->input_shape(), c.model_path);
  // A window is Collision only from the Collision probability the model's operating point
  // records (as in the loop); plain argmax where it records none.
  const auto& point = c.net.recipe.operating_point;
  std::vector<double> us;
  const auto rows = data::classify_windows(log, range, spec, *tensor, *c.net.net,
                                           point ? point->collision_probability : 0.0f, &us);
  std::vector<std::int64_t> ms;
  std::vector<std::uint8_t> pred;
  for (const auto& r : rows) ms.push_back(r.time_ms), pred.push_back(std::uint8_t(r.predicted()));

  // Detection delay of every labelled collision that starts in the range: when the first window
  // classified Collision was complete (its decision point + its tail), after the onset.
  apps::JsonReport j;
  const auto& cls = c.net.info.classes;
  const int coll = int(std::find(cls.begin(), cls.end(), "Collision") - cls.begin());
  const std::string delays =
      !log.label.empty() && coll < int(cls.size())
          ? apps::window_hit_lines(data::window_hits(log, rows, spec, range, coll), j)
          : std::string();

  apps::Staging st(c.out_dir);
  const std::string sum =
      "log: " + source + ", joint " + std::to_string(*q.joint) + " (" + log.joint_names[col] +
      "), " + std::to_string(*q.start) + ".." + std::to_string(*q.end) + " ms every " +
      std::to_string(q.stride) + " ms\n" +
      (point ? "operating_point=" + rt::to_string(*point) + " source=model\n" : std::string()) +
      apps::prediction_summary(rows, cls) + delays + "latency: " + apps::latency_text(us) +
      " per window (spectrogram and network)\n";
  const std::string csv = c.csv.empty() ? st.path("predictions.csv") : c.csv;
  data::write_predictions_csv(csv, rows, cls);
  image::write_png(st.path("timeline.png"),
                   plot::plot_timeline(log, col, ms, pred,
                                       "cacc-predict: " + fs::path(source).filename().string() +
                                           ", joint " + std::to_string(*q.joint) + ", " +
                                           fs::path(c.model_path).filename().string()));
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) { os << sum; });
  st.commit();
  const std::string csv_out = c.csv.empty() ? st.final_path("predictions.csv") : c.csv;
  j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/log", source);
  j.put("/joint", *q.joint), j.put("/joint_name", log.joint_names[col]);
  j.put("/start_ms", *q.start), j.put("/end_ms", *q.end), j.put("/stride_ms", q.stride);
  if (point) apps::put_operating_point(j, "/operating_point", *point);
  apps::put_prediction_summary(j, rows, cls);
  apps::put_latency_ms(j, "/latency_ms", us);
  j.put("/outputs/predictions_csv", csv_out);
  j.put("/outputs/timeline_png", st.final_path("timeline.png"));
  j.put("/outputs/summary", st.final_path("summary.txt"));
  finish(c, j, sum, {csv_out, st.final_path("timeline.png"), st.final_path("summary.txt")});
  return 0;
}

// --- a torque log through the real-time loop --------------------------------------------------

/// The whole log through the real-time loop cacc-replay runs, at the operating point the model
/// records: the arm's state per tick, detection against the labels, the tick latency, a
/// whole-arm timeline.
int predict_loop(Common& c, const registry::ModelLoop& loop, const io::TorqueLog& unordered,
                 const std::string& source) {
  const io::TorqueLog log = loop.joints_of(unordered, source); // the model's joints, by id
  const rt::StreamConfig cfg = loop.config();
  const auto& point = loop.recipe.operating_point;
  const data::WindowSpec& spec = loop.spec();
  data::check_rate(log, source, spec.rate_hz(), "the model's");
  if (log.samples() < std::size_t(spec.length))
    throw Error(source + ": " + std::to_string(log.samples()) +
                " samples, fewer than one window of " + std::to_string(spec.length) +
                ": nothing would be classified");
  apps::Staging st(c.out_dir);
  if (::isatty(2)) std::cerr << "  " << log.samples() << " ticks through the loop...\n";
  const registry::LoopRun r = loop.run(log, loop.members, cfg, false);

  apps::JsonReport j;
  j.put("/log", source), j.put("/model", c.model_path), j.put("/network", loop.net);
  j.put("/representation", loop.recipe.representation), j.put("/schedule", loop.schedule);
  j.put("/ticks", log.samples());
  apps::put_operating_point(j, "/operating_point", point.value_or(rt::OperatingPoint{}));
  j.put("/operating_point_source", point ? "model" : "default");
  char b[256];
  std::snprintf(b, sizeof b, "network=%s representation=%s schedule=%s ticks=%zu\n",
                loop.net.c_str(), loop.recipe.representation.c_str(), loop.schedule.c_str(),
                log.samples());
  std::string sum = b + ("operating_point=" + rt::to_string(point.value_or(rt::OperatingPoint{})) +
                         " source=" + (point ? "model" : "default") + "\n");
  // What the arm was called, tick by tick (the loop's debounced state), and how often rightly.
  sum += apps::state_lines(eval::state_counts(r.state, log.label), j);
  eval::DetectionEvents ev;
  if (!log.label.empty()) {
    ev = eval::detection_events(log.label, r.state,
                                rt::detection_rules(spec.period_ms, cfg.hold_ticks));
    const eval::Detection d = eval::detect(log.time_ms, ev);
    apps::put_detection(j, "/detection", d);
    sum +=
        apps::detection_lines(d) + apps::loop_collision_lines(ev, log.time_ms, spec.period_ms, j);
  } else {
    sum += "labels=none\n";
  }
  std::snprintf(b, sizeof b, "tick_latency_us p50=%.1f p99.9=%.1f max=%.1f\n",
                eval::quantile(r.latency_us, 0.5), eval::quantile(r.latency_us, 0.999),
                eval::quantile(r.latency_us, 1.0));
  sum += b + ("heap_allocations_in_loop=" + std::to_string(r.allocations) + "\n") +
         apps::fault_line(r, log);
  apps::put_latency(j, "/tick_latency_us", r.latency_us);
  j.put("/heap_allocations_in_loop", r.allocations);
  j.put("/sensor_fault_ticks", r.fault_ticks);

  image::write_png(st.path("timeline.png"),
                   plot::plot_arm_timeline(log, r.state, ev,
                                           "cacc-predict: " + fs::path(source).filename().string() +
                                               ", " + fs::path(c.model_path).filename().string() +
                                               " in the real-time loop"));
  data::write_events_csv(st.path("events.csv"), ev, log.time_ms, spec.period_ms);
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) {
    os << "log: " << source << "\nmodel: " << c.model_path << "\n" << sum;
  });
  st.commit();
  j.put("/outputs/timeline_png", st.final_path("timeline.png"));
  j.put("/outputs/events_csv", st.final_path("events.csv"));
  j.put("/outputs/summary", st.final_path("summary.txt"));
  c.net.name = loop.net;
  finish(
      c, j, sum,
      {st.final_path("timeline.png"), st.final_path("events.csv"), st.final_path("summary.txt")});
  return 0;
}

// --- preprocessed tensors ---------------------------------------------------------------------

int predict_raw(Common& c, const std::string& input, const std::string& dataset) {
  auto& net = *c.net.net;
  const auto batch = io::read_tensor_batch(input, dataset, net.input_shape());
  const std::size_t k = net.output_size();
  std::vector<float> probs(batch.n * k);
  net.forward_batch(batch.data, probs);
  std::vector<eval::Prediction> rows;
  for (std::size_t i = 0; i < batch.n; ++i)
    rows.push_back({std::to_string(i),
                    std::vector<float>(probs.begin() + std::ptrdiff_t(i * k),
                                       probs.begin() + std::ptrdiff_t((i + 1) * k)),
                    -1});
  data::write_predictions_csv(c.csv, rows, c.net.info.classes);
  apps::JsonReport j;
  j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/input", input);
  apps::put_prediction_summary(j, rows, c.net.info.classes);
  j.put("/outputs/predictions_csv", c.csv);
  finish(c, j, apps::prediction_summary(rows, c.net.info.classes), {c.csv});
  return 0;
}

} // namespace cacc::apps::predict
