// cacc-predict: classify contact states with a model file, from spectrogram images, from a torque
// log (windows made on the fly, or the whole log through the real-time loop) or from
// preprocessed tensors.
//   cacc-predict                                   the main job: the shipped model in the
//                                                  real-time loop over the built-in 5-minute log
//   cacc-predict --input DIR [--split Test]        every PNG in DIR, or a thesis dataset's split
//   cacc-predict --input LOG.h5 [--loop]           a log through the loop (a whole-arm model's
//                                                  default), detection scored where labelled
//   cacc-predict --input LOG.h5 --joint J --start MS --end MS
//   cacc-predict --raw --input X.h5 --csv OUT.csv  probabilities of an [N, H, W, C] batch
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/thesis_images.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/preprocess.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/io/tensor_file.hpp"
#include "cacc/plot/log.hpp"
#include "cacc/realtime/calibrate.hpp"
#include "cacc/realtime/operating_point.hpp"
#include "cacc/realtime/stream.hpp"
#include "cacc/registry/loops.hpp"
#include "cacc/registry/networks.hpp"
#include "cacc/sim/simulator.hpp"
#include "common/default_model.hpp"
#include "common/flags.hpp"
#include "common/json_report.hpp"
#include "common/log_options.hpp"
#include "common/loop_messages.hpp"
#include "common/staging.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace cacc;

namespace {

std::string shortest(float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

struct Row {
  std::string name;
  std::vector<float> p;
  int truth = -1;            ///< -1: unknown
  std::int64_t time_ms = -1; ///< a log's window: its decision point (-1: an image or a tensor)
  int joint = -1;            ///< a log's window: its joint id
  /// A log's windows: the class the loop would call (the model's Collision probability); -1:
  /// the argmax.
  int called = -1;
  int predicted() const {
    return called >= 0 ? called : int(std::max_element(p.begin(), p.end()) - p.begin());
  }
};

/// Per-prediction wall time (input to probabilities), first and following apart.
struct Latency {
  std::vector<double> us;
  /// The figures both outputs show, in ms: the first prediction, the median and maximum of the
  /// following ones (NaN when there are none).
  struct Figures {
    double first = NAN, following_median = NAN, following_max = NAN;
  };
  Figures figures() const {
    Figures f;
    if (us.empty()) return f;
    std::vector<double> rest(us.begin() + 1, us.end());
    std::sort(rest.begin(), rest.end());
    f.first = us[0] / 1e3;
    if (!rest.empty())
      f.following_median = rest[rest.size() / 2] / 1e3, f.following_max = rest.back() / 1e3;
    return f;
  }
  std::string str() const {
    if (us.empty()) return "no predictions";
    const Figures f = figures();
    char buf[160];
    if (us.size() == 1)
      std::snprintf(buf, sizeof buf, "first %.3f ms", f.first);
    else
      std::snprintf(buf, sizeof buf, "first %.3f ms, following median %.3f ms, max %.3f ms",
                    f.first, f.following_median, f.following_max);
    return buf;
  }
  void put(apps::JsonReport& j, const std::string& at) const {
    if (us.empty()) return;
    const Figures f = figures();
    j.put(at + "/first", f.first);
    j.put(at + "/following_median", f.following_median);
    j.put(at + "/following_max", f.following_max);
  }
};

class Clock {
public:
  void start() { t0_ = std::chrono::steady_clock::now(); }
  double us() const {
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0_)
        .count();
  }

private:
  std::chrono::steady_clock::time_point t0_;
};

void write_csv(const std::string& path, const std::vector<Row>& rows,
               const std::vector<std::string>& classes) {
  io::write_text_atomically(path, [&](std::ostream& os) {
    // A log's windows also say where they are: time_ms (the decision point), joint, and the
    // label there when the log has labels (-1: none).
    const bool timed = !rows.empty() && rows.front().time_ms >= 0;
    os << "path;class_id;label";
    for (std::size_t c = 0; c < classes.size(); ++c) os << ";p" << c;
    os << (timed ? ";time_ms;joint;true_class_id\n" : "\n");
    for (const auto& r : rows) {
      const int b = r.predicted();
      os << r.name << ";" << b << ";" << classes[std::size_t(b)];
      for (float v : r.p) os << ";" << shortest(v);
      if (timed) os << ";" << r.time_ms << ";" << r.joint << ";" << r.truth;
      os << "\n";
    }
  });
}

/// Count per class, and the accuracy when the true classes are known: computed once for both the
/// text summary and the JSON report.
struct Summary {
  std::size_t predictions = 0, known = 0, right = 0;
  std::vector<std::size_t> count; ///< per class
  Summary(const std::vector<Row>& rows, std::size_t classes)
      : predictions(rows.size()), count(classes, 0) {
    for (const auto& r : rows) {
      ++count[std::size_t(r.predicted())];
      if (r.truth >= 0) ++known, right += r.truth == r.predicted();
    }
  }
  double accuracy() const { return double(right) / double(known); }
};

std::string summary(const std::vector<Row>& rows, const std::vector<std::string>& classes) {
  const Summary s(rows, classes.size());
  std::ostringstream os;
  os << "predictions: " << s.predictions << "\n";
  for (std::size_t c = 0; c < classes.size(); ++c)
    os << "  " << classes[c] << ": " << s.count[c] << "\n";
  if (s.known) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", s.accuracy());
    os << "accuracy: " << buf << " (" << s.right << " of " << s.known << " labelled)\n";
  }
  return os.str();
}

/// summary()'s figures under the report's root: predictions, counts per class, and with true
/// classes the accuracy and how many were labelled.
void put_summary(apps::JsonReport& j, const std::vector<Row>& rows,
                 const std::vector<std::string>& classes) {
  const Summary s(rows, classes.size());
  j.put("/predictions", s.predictions);
  for (std::size_t c = 0; c < classes.size(); ++c)
    j.put("/counts/" + apps::json_key(classes[c]), s.count[c]);
  j.put("/labelled", s.known);
  if (s.known)
    j.put("/accuracy", s.accuracy());
  else
    j.put_null("/accuracy");
}

struct Common {
  registry::LoadedNetwork net;
  std::string model_path, out_dir, csv;
  bool json = false; ///< stdout: one JSON object of the results, nothing else
};

// --- images -----------------------------------------------------------------------------------

int predict_images(Common& c, const std::string& input, const std::string& split) {
  std::vector<std::pair<std::string, int>> items; // path, true class
  if (fs::is_regular_file(fs::path(input) / "labels.csv")) {
    if (!fs::is_regular_file(fs::path(input) / (split + ".csv"))) {
      std::string have;
      for (const char* s : {"Train", "Test", "Predict"})
        if (fs::is_regular_file(fs::path(input) / (std::string(s) + ".csv")))
          have += (have.empty() ? "" : ", ") + std::string(s);
      throw Error(input + ": a thesis dataset without the split '" + split + "' (it has " +
                  (have.empty() ? "none" : have) + "; pick one with --split)");
    }
    const auto ds = data::read_thesis_dataset(input, split, false);
    if (ds.class_names != c.net.info.classes)
      throw Error(input + ": its classes (labels.csv) differ from the model's");
    for (const auto& s : ds.samples) items.push_back({s.path, s.class_id});
  } else {
    if (fs::is_regular_file(input)) // one image
      items.push_back({input, -1});
    else
      for (const auto& e : fs::directory_iterator(input))
        if (e.is_regular_file() && e.path().extension() == ".png")
          items.push_back({e.path().string(), -1});
    std::sort(items.begin(), items.end());
  }
  if (items.empty()) throw Error(input + ": no PNG images in it");

  const auto& pp = c.net.recipe.preprocess;
  const DynShape in = c.net.net->input_shape();
  // Images are the thesis's representation; a profile model reads each image's spectrum profile.
  const std::string& rep = c.net.recipe.representation;
  const auto profile = dsp::profile_params_of(rep);
  if (dsp::whole_arm_representation(rep))
    throw Error(c.model_path + ": a whole-arm model ('" + rep +
                "'); an image shows one joint's window (predict a log instead)");
  if (rep != "thesis" && !profile)
    throw Error(c.model_path + ": a model of '" + rep +
                "' tensors; images are the thesis's representation (predict a log instead)");
  if (profile && DynShape{1, dsp::profile_bins, profile->channels()} != in)
    throw Error(c.model_path + ": its representation '" + rep + "' does not fit its network " +
                in.str());
  if (!profile && DynShape{pp.size, pp.size, 3} != in)
    throw Error(c.model_path + ": it preprocesses images to " + std::to_string(pp.size) + "x" +
                std::to_string(pp.size) + "x3 but its network takes " + in.str());
  const std::size_t k = c.net.net->output_size();
  apps::Staging st(c.out_dir);
  std::vector<Row> rows;
  std::vector<float> x(in.size());
  Latency lat;
  Clock clk;
  const bool tty = ::isatty(2);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto& [path, truth] = items[i];
    Row r{fs::path(path).filename().string(), std::vector<float>(k), truth};
    clk.start();
    const cv::Mat rgb = image::load_rgb(path);
    if (profile)
      image::image_profile(rgb, *profile, x.data(), path);
    else
      image::preprocess(rgb, pp, x);
    c.net.net->forward_batch(x, r.p);
    lat.us.push_back(clk.us());
    // The image with its predicted label, as in the thesis's figure.
    cv::Mat shown = rgb.clone();
    const int b = r.predicted();
    char text[96];
    std::snprintf(text, sizeof text, "%s %.2f", c.net.info.classes[std::size_t(b)].c_str(),
                  double(r.p[std::size_t(b)]));
    const double scale = std::max(0.5, rgb.cols / 600.0);
    int base = 0;
    const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 2, &base);
    cv::rectangle(shown, {5, 5}, {15 + ts.width, 15 + ts.height + base}, {255, 255, 255},
                  cv::FILLED);
    cv::putText(shown, text, {10, 10 + ts.height}, cv::FONT_HERSHEY_SIMPLEX, scale,
                truth < 0 || truth == b ? cv::Scalar(0, 0, 0) : cv::Scalar(200, 0, 0), 2,
                cv::LINE_AA);
    image::write_png(st.path("images/" + r.name), shown);
    rows.push_back(std::move(r));
    if (tty && (i % 50 == 0 || i + 1 == items.size()))
      std::cerr << "\r  " << i + 1 << "/" << items.size() << " images" << std::flush;
  }
  if (tty) std::cerr << "\n";
  const std::string sum = summary(rows, c.net.info.classes) + "latency: " + lat.str() + "\n";
  const bool csv_inside = c.csv.empty();
  write_csv(csv_inside ? st.path("predictions.csv") : c.csv, rows, c.net.info.classes);
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) { os << sum; });
  st.commit();
  if (c.json) {
    apps::JsonReport j;
    j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/input", input);
    if (fs::is_regular_file(fs::path(input) / "labels.csv")) j.put("/split", split);
    put_summary(j, rows, c.net.info.classes);
    lat.put(j, "/latency_ms");
    j.put("/outputs/images", st.final_path("images/"));
    j.put("/outputs/predictions_csv", csv_inside ? st.final_path("predictions.csv") : c.csv);
    j.put("/outputs/summary", st.final_path("summary.txt"));
    std::fputs(j.dump().c_str(), stdout);
    return 0;
  }
  std::cout << "model: " << c.model_path << " (" << c.net.name << ")\n" << sum;
  std::cout << "wrote " << st.final_path("images/") << " (" << rows.size() << " labelled images), "
            << (csv_inside ? st.final_path("predictions.csv") : c.csv) << ", "
            << st.final_path("summary.txt") << "\n";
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
  // ms of a window from its decision point to its end (one sample period after its last sample)
  const int tail = spec.tail_ms() + spec.period_ms;
  const auto [first, last] = data::window_range(log, spec);
  if (!q.start)
    q.start = ask("--start", "start ms (windows exist for " + std::to_string(first) + ".." +
                                 std::to_string(last) + ")");
  if (!q.end) q.end = ask("--end", "end ms (exclusive)");
  if (*q.end <= *q.start)
    throw Error("--end (" + std::to_string(*q.end) + ") must be after --start (" +
                std::to_string(*q.start) + ")");
  if (*q.start < first || *q.end - 1 > last)
    throw Error("the time range [" + std::to_string(*q.start) + ", " + std::to_string(*q.end) +
                ") ms is outside " + source + ": its windows are centred on " +
                std::to_string(first) + ".." + std::to_string(last) + " ms");
  if (q.stride < 1) throw Error("--stride must be at least 1 ms");

  const std::string& rep = c.net.recipe.representation;
  if (dsp::whole_arm_representation(rep))
    throw Error(c.model_path + ": a multi-joint model; cacc-predict takes one joint per run");
  auto tensor = dsp::make_window_tensor(rep, c.net.recipe.preprocess);
  const DynShape in = c.net.net->input_shape();
  if (tensor->elems() != in.size())
    throw Error(c.model_path + ": its representation '" + rep + "' makes " +
                std::to_string(tensor->elems()) + " values per window, its network takes " +
                in.str());
  const std::size_t k = c.net.net->output_size();
  const bool labelled = !log.label.empty();
  // A window is Collision only from the Collision probability the model's operating point
  // records (as in the loop); plain argmax where it records none.
  const auto& point = c.net.recipe.operating_point;
  const float threshold = point ? point->collision_probability : 0.0f;

  std::vector<Row> rows;
  std::vector<std::int64_t> ms;
  std::vector<std::uint8_t> pred;
  std::vector<double> buf(std::size_t(spec.length));
  std::vector<float> x(in.size());
  Latency lat;
  Clock clk;
  for (std::int64_t t = *q.start; t < *q.end; t += q.stride) {
    // A decision point is a sample: below 1 kHz, the milliseconds between samples are skipped.
    if (const std::size_t i = log.index_at(t);
        spec.period_ms > 1 && (i >= log.samples() || log.time_ms[i] != t))
      continue;
    Row r{data::window_file_name(*q.joint, t), std::vector<float>(k), -1, t, *q.joint};
    clk.start();
    data::window_at(log, col, t, spec, buf);
    tensor->compute(buf, x.data());
    c.net.net->forward_batch(x, r.p);
    lat.us.push_back(clk.us());
    if (threshold > 0 && k == 3) r.called = rt::window_class(r.p, threshold);
    // With three classes, Contact+Collision (3) is a Collision.
    if (labelled) r.truth = std::min<int>(log.label[log.index_at(t)], int(k) - 1);
    ms.push_back(t);
    pred.push_back(std::uint8_t(r.predicted()));
    rows.push_back(std::move(r));
  }

  // Detection delay of every labelled collision that starts in the range: when the first window
  // classified Collision was complete (its decision point + tail), after the onset.
  std::ostringstream delays;
  apps::JsonReport j;
  const auto& cls = c.net.info.classes;
  const int coll = int(std::find(cls.begin(), cls.end(), "Collision") - cls.begin());
  if (labelled && coll < int(cls.size())) {
    const std::size_t i0 = log.index_at(*q.start), i1 = log.index_at(*q.end - 1);
    std::vector<eval::Episode> in_range; // (one from the first sample has no known onset)
    for (const eval::Episode& ep : eval::collision_episodes(log.label))
      if (ep.begin >= std::max<std::size_t>(i0, 1) && ep.begin <= i1) in_range.push_back(ep);
    const auto called = [&](std::int64_t t) {
      const auto it = std::lower_bound(ms.begin(), ms.end(), t);
      return it != ms.end() && *it == t && pred[std::size_t(it - ms.begin())] == coll;
    };
    const auto hits = eval::window_detections(in_range, log.time_ms, spec.period_ms, tail,
                                              {*q.start, *q.end - 1, q.stride}, called);
    for (std::size_t n = 0; n < hits.size(); ++n) {
      const eval::WindowHit& h = hits[n];
      const std::string at = "/collisions/" + std::to_string(n);
      j.put(at + "/time_ms", h.onset_ms), j.put(at + "/duration_ms", h.duration_ms);
      j.put(at + "/detected", h.window_ms.has_value());
      if (h.window_ms)
        j.put(at + "/window_ms", *h.window_ms), j.put(at + "/delay_ms", h.delay_ms());
      delays << "collision " << n + 1 << " at " << h.onset_ms << " ms (" << h.duration_ms
             << " ms long): ";
      if (h.window_ms)
        delays << "detected by the window of " << *h.window_ms << " ms, delay " << h.delay_ms()
               << " ms\n";
      else
        delays << "missed\n";
    }
    if (hits.empty()) delays << "no labelled collision starts in the range\n";
  }

  apps::Staging st(c.out_dir);
  const std::string sum =
      "log: " + source + ", joint " + std::to_string(*q.joint) + " (" + log.joint_names[col] +
      "), " + std::to_string(*q.start) + ".." + std::to_string(*q.end) + " ms every " +
      std::to_string(q.stride) + " ms\n" +
      (point ? "operating_point=" + rt::to_string(*point) + " source=model\n" : std::string()) +
      summary(rows, cls) + delays.str() + "latency: " + lat.str() +
      " per window (spectrogram and network)\n";
  const bool csv_inside = c.csv.empty();
  write_csv(csv_inside ? st.path("predictions.csv") : c.csv, rows, cls);
  image::write_png(st.path("timeline.png"),
                   plot::plot_timeline(log, col, ms, pred,
                                       "cacc-predict: " + fs::path(source).filename().string() +
                                           ", joint " + std::to_string(*q.joint) + ", " +
                                           fs::path(c.model_path).filename().string()));
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) { os << sum; });
  st.commit();
  if (c.json) {
    j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/log", source);
    j.put("/joint", *q.joint), j.put("/joint_name", log.joint_names[col]);
    j.put("/start_ms", *q.start), j.put("/end_ms", *q.end), j.put("/stride_ms", q.stride);
    if (point) apps::put_operating_point(j, "/operating_point", *point);
    put_summary(j, rows, cls);
    lat.put(j, "/latency_ms");
    j.put("/outputs/predictions_csv", csv_inside ? st.final_path("predictions.csv") : c.csv);
    j.put("/outputs/timeline_png", st.final_path("timeline.png"));
    j.put("/outputs/summary", st.final_path("summary.txt"));
    std::fputs(j.dump().c_str(), stdout);
    return 0;
  }
  std::cout << "model: " << c.model_path << " (" << c.net.name << ")\n" << sum;
  std::cout << "wrote " << (csv_inside ? st.final_path("predictions.csv") : c.csv) << ", "
            << st.final_path("timeline.png") << ", " << st.final_path("summary.txt") << "\n";
  return 0;
}

// --- a torque log through the real-time loop --------------------------------------------------

/// The whole log through the real-time loop cacc-replay runs, at the operating point the model
/// records: the arm's state per tick, detection against the labels, the tick latency, a
/// whole-arm timeline.
int predict_loop(const std::string& model_path, const registry::ModelLoop& loop,
                 const io::TorqueLog& unordered, const std::string& source,
                 const std::string& out_dir, bool json) {
  const io::TorqueLog log = loop.joints_of(unordered, source); // the model's joints, by id
  const rt::StreamConfig cfg = loop.config();
  const auto& point = loop.recipe.operating_point;
  const data::WindowSpec& spec = loop.spec();
  data::check_rate(log, source, spec.rate_hz(), "the model's");
  if (log.joints() != std::size_t(registry::loop_joints))
    throw Error(source + ": " + std::to_string(log.joints()) +
                " joints; the real-time loop is compiled for " +
                std::to_string(registry::loop_joints));
  if (log.samples() < std::size_t(spec.length))
    throw Error(source + ": " + std::to_string(log.samples()) +
                " samples, fewer than one window of " + std::to_string(spec.length) +
                ": nothing would be classified");
  apps::Staging st(out_dir);
  if (::isatty(2)) std::cerr << "  " << log.samples() << " ticks through the loop...\n";
  const registry::LoopRun r = loop.run(log, loop.members, cfg, false);

  const std::size_t n = log.samples();
  const bool labelled = !log.label.empty();
  std::ostringstream out;
  apps::JsonReport j;
  j.put("/log", source), j.put("/model", model_path), j.put("/network", loop.net);
  j.put("/representation", loop.recipe.representation), j.put("/schedule", loop.schedule);
  j.put("/ticks", log.samples());
  apps::put_operating_point(j, "/operating_point", point.value_or(rt::OperatingPoint{}));
  j.put("/operating_point_source", point ? "model" : "default");
  char b[256];
  std::snprintf(b, sizeof b, "network=%s representation=%s schedule=%s ticks=%zu\n",
                loop.net.c_str(), loop.recipe.representation.c_str(), loop.schedule.c_str(), n);
  out << b << "operating_point=" << rt::to_string(point.value_or(rt::OperatingPoint{}))
      << " source=" << (point ? "model" : "default") << "\n";
  // What the arm was called, tick by tick (the loop's debounced state), and how often rightly.
  std::size_t count[3] = {0, 0, 0}, right = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ++count[std::min<int>(r.state[i], 2)];
    if (labelled) right += std::min<int>(log.label[i], 2) == r.state[i];
  }
  out << "predictions: " << n << " ticks of arm state\n";
  const char* names[3] = {"No Contact", "Contact", "Collision"};
  for (int c = 0; c < 3; ++c) out << "  " << names[c] << ": " << count[c] << "\n";
  for (int c = 0; c < 3; ++c) j.put(std::string("/counts/") + names[c], count[c]);
  j.put("/labels", labelled);
  eval::DetectionEvents ev;
  if (labelled) {
    std::snprintf(b, sizeof b, "accuracy: %.4f (the arm state against the label, per tick)\n",
                  double(right) / double(n));
    out << b;
    const eval::DetectionRules rules = rt::detection_rules(spec.period_ms, cfg.hold_ticks);
    ev = eval::detection_events(log.label, r.state, rules);
    const eval::Detection d = eval::detect(log.time_ms, ev);
    out << apps::detection_lines(d);
    j.put("/accuracy", double(right) / double(n));
    apps::put_detection(j, "/detection", d);
    for (std::size_t c = 0; c < ev.collisions.size(); ++c) {
      const auto& ep = ev.collisions[c];
      const std::string at = "/collisions/" + std::to_string(c);
      j.put(at + "/time_ms", log.time_ms[ep.begin]);
      j.put(at + "/duration_ms", eval::duration_ms(ep, log.time_ms, spec.period_ms));
      j.put(at + "/detected", ev.detected_at[c] >= 0);
      if (ev.detected_at[c] >= 0)
        j.put(at + "/delay_ms",
              log.time_ms[std::size_t(ev.detected_at[c])] - log.time_ms[ep.begin]);
      out << "collision " << c + 1 << " at " << log.time_ms[ep.begin] << " ms ("
          << eval::duration_ms(ep, log.time_ms, spec.period_ms) << " ms long): ";
      if (ev.detected_at[c] >= 0)
        out << "detected, delay "
            << log.time_ms[std::size_t(ev.detected_at[c])] - log.time_ms[ep.begin] << " ms\n";
      else
        out << "missed\n";
    }
  } else {
    out << "labels=none\n";
  }
  std::snprintf(b, sizeof b, "tick_latency_us p50=%.1f p99.9=%.1f max=%.1f\n",
                eval::quantile(r.latency_us, 0.5), eval::quantile(r.latency_us, 0.999),
                eval::quantile(r.latency_us, 1.0));
  out << b << "heap_allocations_in_loop=" << r.allocations << "\n" << apps::fault_line(r, log);
  const std::string sum = out.str();
  for (std::size_t a = 0; a < ev.alarms.size(); ++a)
    j.put("/false_alarms_ms/" + std::to_string(a), log.time_ms[ev.alarms[a]]);
  apps::put_latency(j, "/tick_latency_us", r.latency_us);
  j.put("/heap_allocations_in_loop", r.allocations);
  j.put("/sensor_fault_ticks", r.fault_ticks);

  image::write_png(st.path("timeline.png"),
                   plot::plot_arm_timeline(log, r.state, ev,
                                           "cacc-predict: " + fs::path(source).filename().string() +
                                               ", " + fs::path(model_path).filename().string() +
                                               " in the real-time loop"));
  io::write_text_atomically(st.path("events.csv"), [&](std::ostream& os) {
    os << "event;time_ms;duration_ms;found;delay_ms\n";
    for (std::size_t c = 0; c < ev.collisions.size(); ++c) {
      const auto& ep = ev.collisions[c];
      os << "collision;" << log.time_ms[ep.begin] << ';'
         << eval::duration_ms(ep, log.time_ms, spec.period_ms) << ';'
         << (ev.detected_at[c] >= 0 ? "1;" : "0;");
      if (ev.detected_at[c] >= 0)
        os << log.time_ms[std::size_t(ev.detected_at[c])] - log.time_ms[ep.begin];
      os << '\n';
    }
    for (std::size_t a : ev.alarms) os << "false_alarm;" << log.time_ms[a] << ";;;\n";
  });
  io::write_text_atomically(st.path("summary.txt"), [&](std::ostream& os) {
    os << "log: " << source << "\nmodel: " << model_path << "\n" << sum;
  });
  st.commit();
  if (json) {
    j.put("/outputs/timeline_png", st.final_path("timeline.png"));
    j.put("/outputs/events_csv", st.final_path("events.csv"));
    j.put("/outputs/summary", st.final_path("summary.txt"));
    std::fputs(j.dump().c_str(), stdout);
    return 0;
  }
  std::cout << "model: " << model_path << " (" << loop.net << ")\n" << sum;
  std::cout << "wrote " << st.final_path("timeline.png") << ", " << st.final_path("events.csv")
            << ", " << st.final_path("summary.txt") << "\n";
  return 0;
}

// --- preprocessed tensors ---------------------------------------------------------------------

int predict_raw(Common& c, const std::string& input, const std::string& dataset) {
  auto& net = *c.net.net;
  const auto batch = io::read_tensor_batch(input, dataset, net.input_shape());
  const std::size_t k = net.output_size();
  std::vector<float> probs(batch.n * k);
  net.forward_batch(batch.data, probs);
  std::vector<Row> rows;
  for (std::size_t i = 0; i < batch.n; ++i)
    rows.push_back({std::to_string(i),
                    std::vector<float>(probs.begin() + std::ptrdiff_t(i * k),
                                       probs.begin() + std::ptrdiff_t((i + 1) * k)),
                    -1});
  write_csv(c.csv, rows, c.net.info.classes);
  if (c.json) {
    apps::JsonReport j;
    j.put("/model", c.model_path), j.put("/network", c.net.name), j.put("/input", input);
    put_summary(j, rows, c.net.info.classes);
    j.put("/outputs/predictions_csv", c.csv);
    std::fputs(j.dump().c_str(), stdout);
    return 0;
  }
  std::cout << "model: " << c.model_path << " (" << c.net.name << ")\n"
            << summary(rows, c.net.info.classes) << "wrote " << c.csv << "\n";
  return 0;
}

/// The built-in sample: a simulated 5-minute log (seed 1, the calibrated sensing model; the
/// default model was trained and calibrated on other seeds, docs/default-model.md).
io::TorqueLog sample_log(double seconds) {
  return sim::simulate({.seed = 1, .duration_s = seconds});
}

/// The joint of `log` that feels its collisions most.
int loudest_joint(const io::TorqueLog& log) {
  std::size_t best = 0;
  double best_e = -1;
  for (std::size_t j = 0; j < log.joints(); ++j) {
    double e = 0;
    for (std::size_t i = 0; i < log.samples(); ++i)
      if (eval::is_collision(log.label[i])) e += log.at(i, j) * log.at(i, j);
    if (e > best_e) best_e = e, best = j;
  }
  return log.joint_ids[best];
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-predict: classify contact states (No Contact, Contact, Collision) with a cacc "
               "model, from spectrogram images, a torque log or preprocessed tensors. Without "
               "arguments: the shipped model in the real-time loop over the built-in 5-minute "
               "log, into ./predictions/"};
  std::string model, input, csv, dataset = "/x", out_dir = "predictions", split = "Test";
  bool raw = false, loop = false;
  double sample_seconds = 300;
  LogRequest q;
  apps::LogFlags log_flags;
  app.add_option("--model", model,
                 "model file (HDF5, docs/model-format.md; default: models/default-image.h5 for "
                 "images, models/default.h5 for logs)");
  app.add_option("--input,--dataset", input,
                 "a folder of PNGs, a thesis-format dataset (with --split), a torque log (.h5), "
                 "or with --raw a tensor batch");
  app.add_option("--split", split, "split of a thesis-format dataset: Train | Test | Predict")
      ->capture_default_str();
  app.add_option("--joint", q.joint, "log input: joint id");
  app.add_option("--start", q.start, "log input: first decision point, ms");
  app.add_option("--end", q.end, "log input: end of the range, ms (exclusive)");
  app.add_option("--stride", q.stride, "log input: ms between decision points")
      ->capture_default_str();
  app.add_option("--output,--predictions", out_dir, "output directory")->capture_default_str();
  app.add_option("--csv", csv, "CSV path;class_id;label;p0;... (default: OUTPUT/predictions.csv)");
  app.add_flag("--loop", loop,
               "log input: the whole log through the real-time loop at the model's operating "
               "point (the default for a whole-arm model, and for the built-in log unless --joint "
               "is given)");
  app.add_option("--sample-duration", sample_seconds,
                 "without --input: the built-in log's length, s (one simulated task at least)")
      ->check(apps::real_range(1, 3600))
      ->capture_default_str();
  app.add_flag("--raw", raw, "input is an HDF5 tensor batch, already preprocessed ([N, H, W, C])");
  bool json = false;
  app.add_flag("--json", json,
               "print the results as one JSON object instead of text (the outputs are written "
               "as without it)");
  app.add_option("--raw-dataset", dataset, "dataset inside the --raw input file")
      ->capture_default_str();
  int threads = 1;
  apps::threads_flag(app, threads, "--raw input: threads the batch is split over");
  log_flags.add(app);
  app.footer("Examples:\n  cacc-predict --input LOG.h5\n  cacc-predict --model M.h5 --input spec/");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    Common c;
    // Images and thesis-format directories default to the image model, logs to the log model.
    const bool images = !raw && !input.empty() &&
                        (fs::is_directory(input) || fs::path(input).extension() == ".png");
    c.model_path = !model.empty() ? model
                   : images       ? apps::default_image_model()
                                  : apps::default_model();
    // What the file says about itself decides the mode; the file is opened once, and its
    // network goes to the loop or is loaded here for everything else.
    registry::OpenedModel opened = registry::open_model(c.model_path);
    const data::WindowSpec spec = opened.recipe.window;
    const bool windowed = q.joint || q.start || q.end;
    const bool arm_model = dsp::whole_arm_representation(opened.recipe.representation);
    const bool to_loop = !raw && !images && (loop || (!windowed && (input.empty() || arm_model)));
    std::optional<registry::ModelLoop> model_loop;
    if (to_loop) {
      model_loop = registry::loop_for(std::move(opened), c.model_path);
      log_flags.for_loop = true; // --hold-nan: the loop holds them and reports sensor faults
    } else
      c.net = registry::load_network(std::move(opened), raw ? threads : 1);
    c.out_dir = out_dir, c.csv = csv, c.json = json;
    if (raw) {
      if (input.empty()) throw Error("--raw needs --input X.h5");
      if (csv.empty()) c.csv = out_dir + "/predictions.csv", fs::create_directories(out_dir);
      return predict_raw(c, input, dataset);
    }
    // The loop for the built-in log unless a joint's windows are asked for, for a log with
    // --loop or a whole-arm model (one window of every joint: nothing per joint to predict).
    if (loop && windowed)
      throw Error(
          "--loop runs the whole log; --joint, --start and --end pick windows of one joint");
    if (input.empty()) {
      const io::TorqueLog log = sample_log(sample_seconds);
      if (!json)
        std::cout << "no --input: the built-in sample log (simulated, seed 1, "
                  << log.samples() / 1000.0 << " s)\n";
      if (!windowed)
        return predict_loop(c.model_path, *model_loop, log, "the built-in sample log", out_dir,
                            json);
      const auto [first, last] = data::window_range(log, spec);
      if (!q.joint) q.joint = loudest_joint(log);
      if (!q.start) q.start = first;
      if (!q.end) q.end = last + 1;
      return predict_log(c, log, "the built-in sample log", q);
    }
    if (fs::is_directory(input) || fs::path(input).extension() == ".png")
      return predict_images(c, input, split);
    if (!fs::exists(input)) throw Error(input + ": no such file or directory");
    if (to_loop) // (at the model's rate, checked there)
      return predict_loop(c.model_path, *model_loop, log_flags.read_any_rate(input), input, out_dir,
                          json);
    return predict_log(c, log_flags.read_any_rate(input), input, q); // the model's rate, checked
  } catch (const std::exception& e) {
    std::cerr << "cacc-predict: error: " << e.what() << "\n";
    return 1;
  }
}
