#pragma once
/// \file
/// Predicting with a model (cacc-predict's modes, as functions): what is classified (the PNGs of
/// a folder or a thesis dataset's split; a range of one joint's windows of a log), classifying a
/// log's windows as the loop would call them, and the files the predictions go to
/// (predictions.csv; the loop's events.csv).
#include "cacc/core/any_network.hpp"
#include "cacc/core/error.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/dsp/window_spec.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/eval/predictions.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/realtime/operating_point.hpp"
#include "cacc/realtime/recipe.hpp"
#include "cacc/realtime/replay.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cacc::data {

/// An image to classify and its true class (-1: unknown).
struct ImageInput {
  std::string path;
  int truth = -1;
};

/// The images at `input`: a thesis-format dataset's split `split` (its true classes; refused
/// naming the splits it has when it lacks that one, and when its classes are not `classes`),
/// one PNG, or the PNGs of a folder in name order. Refused when there are none.
inline std::vector<ImageInput> image_inputs(const std::string& input, const std::string& split,
                                            const std::vector<std::string>& classes) {
  namespace fs = std::filesystem;
  std::vector<ImageInput> items;
  if (fs::is_regular_file(fs::path(input) / "labels.csv")) {
    if (!fs::is_regular_file(fs::path(input) / (split + ".csv"))) {
      std::string have;
      for (const char* s : {"Train", "Test", "Predict"})
        if (fs::is_regular_file(fs::path(input) / (std::string(s) + ".csv")))
          have += (have.empty() ? "" : ", ") + std::string(s);
      throw Error(input + ": a thesis dataset without the split '" + split + "' (it has " +
                  (have.empty() ? "none" : have) + "; pick one with --split)");
    }
    const auto ds = read_thesis_dataset(input, split, false);
    if (ds.class_names != classes)
      throw Error(input + ": its classes (labels.csv) differ from the model's");
    for (const auto& s : ds.samples) items.push_back({s.path, s.class_id});
  } else {
    if (fs::is_regular_file(input)) // one image
      items.push_back({input, -1});
    else
      for (const auto& e : fs::directory_iterator(input))
        if (e.is_regular_file() && e.path().extension() == ".png")
          items.push_back({e.path().string(), -1});
    std::sort(items.begin(), items.end(),
              [](const ImageInput& a, const ImageInput& b) { return a.path < b.path; });
  }
  if (items.empty()) throw Error(input + ": no PNG images in it");
  return items;
}

/// What a model of recipe `r` and network input `in` reads from a thesis image: the image
/// preprocessed (nullopt) or its spectrum profile (the profile's parameters). Refused, naming
/// `model_path`, for a whole-arm model, a model of other tensors, or a recipe that does not fit
/// the network.
inline std::optional<dsp::ProfileParams> image_reading(const ModelRecipe& r, const DynShape& in,
                                                       const std::string& model_path) {
  const std::string& rep = r.representation;
  const auto profile = dsp::profile_params_of(rep);
  if (dsp::whole_arm_representation(rep))
    throw Error(model_path + ": a whole-arm model ('" + rep +
                "'); an image shows one joint's window (predict a log instead)");
  if (rep != "thesis" && !profile)
    throw Error(model_path + ": a model of '" + rep +
                "' tensors; images are the thesis's representation (predict a log instead)");
  if (profile && DynShape{1, dsp::profile_bins, profile->channels()} != in)
    throw Error(model_path + ": its representation '" + rep + "' does not fit its network " +
                in.str());
  const auto& pp = r.preprocess;
  if (!profile && DynShape{pp.size, pp.size, 3} != in)
    throw Error(model_path + ": it preprocesses images to " + std::to_string(pp.size) + "x" +
                std::to_string(pp.size) + "x3 but its network takes " + in.str());
  return profile;
}

/// The window tensor of a per-joint model of recipe `r` and network input `in`; refused, naming
/// `model_path`, for a whole-arm model or one whose representation does not fit its network.
inline std::unique_ptr<dsp::AnyWindowTensor>
joint_window_tensor(const ModelRecipe& r, const DynShape& in, const std::string& model_path) {
  const std::string& rep = r.representation;
  if (dsp::whole_arm_representation(rep))
    throw Error(model_path + ": a multi-joint model; cacc-predict takes one joint per run");
  auto tensor = dsp::make_window_tensor(rep, r.preprocess);
  if (tensor->elems() != in.size())
    throw Error(model_path + ": its representation '" + rep + "' makes " +
                std::to_string(tensor->elems()) + " values per window, its network takes " +
                in.str());
  return tensor;
}

/// A range of one joint's windows: decision points start, start + stride, ... before end (ms).
struct WindowRange {
  int joint = 0; ///< the joint's id
  std::int64_t start = 0, end = 0;
  int stride = 1;
};

/// Refuses a range `log` (read from `source`) has no windows for under `spec`, naming the range
/// and the decision points it has.
inline void check_window_range(const TorqueLog& log, const std::string& source,
                               const dsp::WindowSpec& spec, const WindowRange& q) {
  const auto [first, last] = window_range(log, spec);
  if (q.end <= q.start)
    throw Error("--end (" + std::to_string(q.end) + ") must be after --start (" +
                std::to_string(q.start) + ")");
  if (q.start < first || q.end - 1 > last)
    throw Error("the time range [" + std::to_string(q.start) + ", " + std::to_string(q.end) +
                ") ms is outside " + source + ": its windows are centred on " +
                std::to_string(first) + ".." + std::to_string(last) + " ms");
  if (q.stride < 1) throw Error("--stride must be at least 1 ms");
}

/// One joint's windows of `log` classified: each window made into `tensor`'s input and through
/// `net`; with three classes and a Collision probability above 0 (a model's operating point), a
/// window is called as the loop calls it (rt::window_class), else by argmax. Below 1 kHz the
/// milliseconds between samples are skipped (a decision point is a sample). Each row holds the
/// window's label where the log has labels (Contact+Collision counts as Collision). `us`
/// receives each window's wall time (window to probabilities), microseconds.
inline std::vector<eval::Prediction> classify_windows(const TorqueLog& log, const WindowRange& q,
                                                      const dsp::WindowSpec& spec,
                                                      dsp::AnyWindowTensor& tensor, AnyNetwork& net,
                                                      float collision_probability,
                                                      std::vector<double>* us = nullptr) {
  const std::size_t col = log.column(q.joint), k = net.output_size();
  const bool labelled = !log.label.empty();
  std::vector<eval::Prediction> rows;
  std::vector<double> buf(std::size_t(spec.length));
  std::vector<float> x(net.input_shape().size());
  for (std::int64_t t = q.start; t < q.end; t += q.stride) {
    if (const std::size_t i = log.index_at(t);
        spec.period_ms > 1 && (i >= log.samples() || log.time_ms[i] != t))
      continue;
    eval::Prediction r{window_file_name(q.joint, t), std::vector<float>(k), -1, t, q.joint};
    const auto t0 = std::chrono::steady_clock::now();
    window_at(log, col, t, spec, buf);
    tensor.compute(buf, x.data());
    net.forward_batch(x, r.p);
    if (us)
      us->push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (collision_probability > 0 && k == 3)
      r.called = rt::window_class(r.p, collision_probability);
    if (labelled) r.truth = std::min<int>(log.label[log.index_at(t)], int(k) - 1);
    rows.push_back(std::move(r));
  }
  return rows;
}

/// Every labelled collision of `log` that starts in the range of `rows` (classify_windows'
/// rows of range `q`; one from the first sample has no known onset), and the first window that
/// called it `collision_class`: eval::window_detections over the range's decision points.
inline std::vector<eval::WindowHit> window_hits(const TorqueLog& log,
                                                const std::vector<eval::Prediction>& rows,
                                                const dsp::WindowSpec& spec, const WindowRange& q,
                                                int collision_class) {
  if (log.label.empty()) return {};
  const std::size_t i0 = log.index_at(q.start), i1 = log.index_at(q.end - 1);
  std::vector<eval::Episode> in_range;
  for (const eval::Episode& ep : eval::collision_episodes(log.label))
    if (ep.begin >= std::max<std::size_t>(i0, 1) && ep.begin <= i1) in_range.push_back(ep);
  const auto called = [&](std::int64_t t) {
    const auto it =
        std::lower_bound(rows.begin(), rows.end(), t,
                         [](const eval::Prediction& r, std::int64_t v) { return r.time_ms < v; });
    return it != rows.end() && it->time_ms == t && it->predicted() == collision_class;
  };
  return eval::window_detections(in_range, log.time_ms, spec.period_ms,
                                 spec.tail_ms() + spec.period_ms, {q.start, q.end - 1, q.stride},
                                 called);
}

/// The joint of a labelled `log` that feels its collisions most (the largest sum of squared
/// torque over Collision samples): its id.
inline int loudest_joint(const TorqueLog& log) {
  std::size_t best = 0;
  double best_e = -1;
  for (std::size_t j = 0; j < log.joints(); ++j) {
    double e = 0;
    for (std::size_t i = 0; i < log.samples(); ++i)
      if (!log.label.empty() && eval::is_collision(log.label[i])) e += log.at(i, j) * log.at(i, j);
    if (e > best_e) best_e = e, best = j;
  }
  return log.joint_ids[best];
}

/// `v` as the shortest decimal that reads back as it.
inline std::string shortest(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// predictions.csv: path;class_id;label;p0;...; a log's windows also time_ms;joint;true_class_id
/// (-1: unlabelled). Written atomically.
inline void write_predictions_csv(const std::string& path,
                                  const std::vector<eval::Prediction>& rows,
                                  const std::vector<std::string>& classes) {
  io::write_text_atomically(path, [&](std::ostream& os) {
    const bool timed = !rows.empty() && rows.front().time_ms >= 0;
    os << "path;class_id;label";
    for (std::size_t c = 0; c < classes.size(); ++c) os << ";p" << c;
    os << (timed ? ";time_ms;joint;true_class_id\n" : "\n");
    for (const auto& r : rows) {
      const int b = r.predicted();
      os << r.name << ";" << b << ";" << classes.at(std::size_t(b));
      for (float v : r.p) os << ";" << shortest(v);
      if (timed) os << ";" << r.time_ms << ";" << r.joint << ";" << r.truth;
      os << "\n";
    }
  });
}

/// events.csv of the loop over a log: event;time_ms;duration_ms;found;delay_ms, a collision a
/// line (found 1 with its delay, or 0), then a line per false alarm. Written atomically.
inline void write_events_csv(const std::string& path, const eval::DetectionEvents& ev,
                             const std::vector<std::int64_t>& time_ms, int period_ms) {
  io::write_text_atomically(path, [&](std::ostream& os) {
    os << "event;time_ms;duration_ms;found;delay_ms\n";
    for (std::size_t c = 0; c < ev.collisions.size(); ++c) {
      const auto& ep = ev.collisions[c];
      os << "collision;" << time_ms[ep.begin] << ';' << eval::duration_ms(ep, time_ms, period_ms)
         << ';' << (ev.detected_at[c] >= 0 ? "1;" : "0;");
      if (ev.detected_at[c] >= 0) os << time_ms[std::size_t(ev.detected_at[c])] - time_ms[ep.begin];
      os << '\n';
    }
    for (std::size_t a : ev.alarms) os << "false_alarm;" << time_ms[a] << ";;;\n";
  });
}

/// The loop's run over `log` (`joints` per tick) as CSV, a tick a line:
/// time_ms;label;state;joint;class;p_collision[;baseline_state], where joint is the column
/// classified on the tick most likely in collision (empty: none classified) and label -1 an
/// unlabelled log; `baseline` (per tick, or empty) adds the last column. Written atomically.
inline void write_loop_trace(const std::string& path, const TorqueLog& log, const rt::ReplayRun& r,
                             std::size_t joints, const std::vector<std::uint8_t>& baseline = {}) {
  io::write_text_atomically(path, [&](std::ostream& os) {
    os << "time_ms;label;state;joint;class;p_collision"
       << (baseline.empty() ? "" : ";baseline_state") << "\n";
    for (std::size_t i = 0; i < log.samples(); ++i) {
      os << log.time_ms[i] << ';' << (log.label.empty() ? -1 : int(log.label[i])) << ';'
         << int(r.state[i]) << ';';
      std::ptrdiff_t best = -1;
      for (std::size_t j = 0; j < joints; ++j)
        if (r.cls[i * joints + j] >= 0 &&
            (best < 0 ||
             r.p_collision[i * joints + j] > r.p_collision[i * joints + std::size_t(best)]))
          best = std::ptrdiff_t(j);
      if (best >= 0)
        os << best << ';' << int(r.cls[i * joints + std::size_t(best)]) << ';'
           << r.p_collision[i * joints + std::size_t(best)];
      else
        os << ";;";
      if (!baseline.empty()) os << ';' << int(baseline[i]);
      os << '\n';
    }
  });
}

} // namespace cacc::data
