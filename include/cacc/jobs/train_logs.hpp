#pragma once
/// \file
/// Training data straight from a robot's labelled logs (cacc-train --logs): every whole-arm
/// window of every log at the logs' own rate, joints and classes, as the real-time loop sees it
/// (decision point at the window's end: lead 90 ms of 100), each tagged with its log, so that the
/// training's grouped validation holds out whole logs (neighbouring windows share all but one
/// sample: a random split would leak). What cacc-dataset --representation profile_arm_detrend
/// --split-by log --lead 90 --test-fraction 0 writes to a file, held in memory instead.
#include "cacc/core/error.hpp"
#include "cacc/data/log_dataset.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/jobs/train_options.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace cacc::jobs {

/// How log windows become training samples.
struct LogWindows {
  std::string representation = "profile_arm_detrend"; ///< a whole-arm one
  int window_ms = 100;                                ///< the window's length (--window-ms)
  int lead_ms = -1;              ///< the decision point; -1: the window's last sample (causal)
  int threads = 2;               ///< threads computing the tensors
  std::size_t max_per_class = 0; ///< at most this many windows a class, at random (0: all)
  std::uint64_t seed = 1;
  /// The profile taper: a Hann over the window's own samples below 1 kHz, matplotlib's rule at
  /// 1 kHz (what cacc-dataset --taper auto does).
  bool own_taper_below_1khz = true;
};

/// Refuses, in one line naming `path`, a log that is unlabelled (`task` is what needs the labels)
/// or not of the arm of `ref` (file `ref_path`): other joints (ids, in order), another class set
/// or another rate. Training logs and validation logs are checked by this one rule.
inline void check_same_arm(const TorqueLog& log, const std::string& path, const TorqueLog& ref,
                           const std::string& ref_path, const std::string& task = "training") {
  if (log.label.empty()) throw Error(path + ": no /label: " + task + " needs labelled logs");
  if (log.joint_ids != ref.joint_ids)
    throw Error(path + ": joints (" + joint_ids_str(log.joint_ids) + ") differ from " + ref_path +
                "'s (" + joint_ids_str(ref.joint_ids) + "): one model reads one arm");
  if (log.classes != ref.classes)
    throw Error(path + ": " + class_set_name(log.classes) + " classes, " + ref_path + " " +
                class_set_name(ref.classes) + " (cacc-convert --classes)");
  if (std::abs(log.sample_rate_hz - ref.sample_rate_hz) > 1e-6 * ref.sample_rate_hz)
    throw Error(path + ": sampled at " + data::rate_str(log.sample_rate_hz) + ", " + ref_path +
                " at " + data::rate_str(ref.sample_rate_hz));
}

/// The whole-arm windows of `logs` (files `paths`, for messages) as training data; refuses, in
/// one line naming the file, logs whose joints (ids, in order), rate or class set differ from the
/// first one's, unlabelled logs, and logs shorter than one window. `out`: progress (null: none).
inline TrainData log_windows(const std::vector<TorqueLog>& logs,
                             const std::vector<std::string>& paths, const LogWindows& w,
                             std::FILE* out = stdout) {
  if (logs.empty()) throw Error("--logs: no logs");
  if (!dsp::whole_arm_representation(w.representation))
    throw Error("--logs trains whole-arm networks; '" + w.representation +
                "' holds one joint a window");
  const TorqueLog& first = logs.front();
  for (std::size_t l = 0; l < logs.size(); ++l)
    check_same_arm(logs[l], paths.at(l), first, paths.front());
  data::LogDatasetOptions o;
  const int period = dsp::window_period_ms(first.sample_rate_hz);
  o.spec = data::window_spec_at(first.sample_rate_hz,
                                w.lead_ms >= 0 ? w.lead_ms : w.window_ms - std::max(period, 1),
                                paths.front(), w.window_ms);
  for (std::size_t l = 0; l < logs.size(); ++l)
    if (logs[l].samples() < std::size_t(o.spec.length))
      throw Error(paths[l] + ": shorter than one window of " + std::to_string(o.spec.length) +
                  " samples");
  o.whole_arm = true, o.split_by_log = true, o.test_fraction = 0;
  o.max_per_class = w.max_per_class, o.seed = w.seed;
  o.stride_ms = o.spec.period_ms; // every sample's window
  const std::vector<data::WindowRef> win = data::enumerate_windows(logs, o);
  if (win.empty()) throw Error("--logs: no windows: the logs are shorter than one window");

  TrainData d;
  d.source = paths.front() +
             (paths.size() > 1 ? " and " + std::to_string(paths.size() - 1) + " more logs" : "");
  dsp::PreprocessParams pp;
  pp.taper = w.own_taper_below_1khz && o.spec.period_ms > 1 ? dsp::Taper::window : dsp::Taper::nfft;
  const int J = int(first.joints());
  const auto probe = dsp::make_window_tensor(w.representation, pp, J);
  d.shape = probe->shape();
  const std::size_t per = probe->elems(), L = std::size_t(o.spec.length);
  if (out)
    std::fprintf(out, "cutting %zu whole-arm windows (%d joints, %s, %d samples) of %zu logs\n",
                 win.size(), J, data::rate_str(o.spec.rate_hz()).c_str(), o.spec.length,
                 logs.size()),
        std::fflush(out);
  d.x.resize(win.size() * per);
  const int threads = std::max(1, w.threads);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        auto tensor = dsp::make_window_tensor(w.representation, pp, J);
        std::vector<double> buf(L * std::size_t(J));
        for (std::size_t s = std::size_t(t); s < win.size(); s += std::size_t(threads)) {
          const auto& r = win[s];
          for (std::size_t j = 0; j < std::size_t(J); ++j)
            data::window_at(logs[r.log], j, r.ms, o.spec, std::span<double>(buf.data() + j * L, L));
          tensor->compute(buf, d.x.data() + s * per);
        }
      } catch (...) {
        errors[std::size_t(t)] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (const auto& r : win) {
    // (three classes: a Collision during a contact, 3, is a Collision)
    d.y.push_back(first.classes == ClassSet::three && r.label > 2 ? 2 : r.label);
    d.group.push_back(std::int64_t(r.log)); // validation holds out whole logs
    d.joint.push_back(-1);
  }
  std::map<std::string, std::string> attrs = {
      {"representation", w.representation},
      {"preprocess", dsp::to_string(pp)},
      {"window_lead", std::to_string(o.spec.lead_ms())},
      {"window_ms", std::to_string(o.spec.span_ms())},
      {"sample_rate_hz", data::number_str(o.spec.rate_hz())},
      {"joint_ids", joint_ids_str(first.joint_ids)}};
  d.recipe = recipe_of(attrs, class_names(first.classes), paths.front());
  return d;
}

} // namespace cacc::jobs
