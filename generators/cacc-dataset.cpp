// cacc-dataset: torque logs -> a dataset, in the thesis's image format or as one HDF5 tensor file.
//   cacc-dataset --logs a.h5 b.h5 --out DIR [--format thesis|h5] [--joints 2 4] [--balance] ...
#include "cacc/cli/flags.hpp"
#include "cacc/cli/log_flags.hpp"
#include "cacc/data/hard_examples.hpp"
#include "cacc/data/log_dataset.hpp"
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/dsp/thesis_tensor.hpp"
#include "cacc/image/io.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/train/memory.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace cacc;

namespace {

/// The classes of a dataset of `classes` classes cut from logs of class set `cs`.
std::vector<std::string> dataset_classes(ClassSet cs, std::size_t classes) {
  if (cs == ClassSet::two) return class_names(cs);
  std::vector<std::string> names = class_names(cs);
  names.push_back("Contact+Collision");
  names.resize(classes);
  return names;
}

std::string file_name(const data::WindowRef& w) {
  std::string n = "window_tau_ext_" + std::to_string(w.joint) + "_spec_" + std::to_string(w.ms);
  if (w.log > 0) n += "_" + std::to_string(w.log); // another recording: the thesis's suffix
  return n + ".png";
}

/// The logs, one log's torques in memory at a time: labels() reads a log and keeps what listing
/// the windows needs, load() reads its torques again for its own windows, release() frees them
/// after. (384 five-minute logs held whole, with every window listed, took over 23 GB and the
/// kernel's OOM killer.)
class LogTorques {
public:
  using Read = std::function<io::TorqueLog(std::size_t)>;
  LogTorques(std::vector<std::string> paths, Read read)
      : paths_(std::move(paths)), read_(std::move(read)) {}
  /// Log l with its torques released (what enumerating the windows needs).
  io::TorqueLog labels(std::size_t l) {
    io::TorqueLog log = read_(l);
    largest_ = std::max(largest_, log.tau.size());
    fingerprints_.push_back(data::recording_fingerprint(log));
    release(log);
    kept_ += log.time_ms.size() * sizeof(std::int64_t) + log.label.size() + log.joint_label.size();
    return log;
  }
  /// Log l's torques into logs[l] (refused if the file changed since its labels were read).
  void load(std::vector<io::TorqueLog>& logs, std::size_t l) const {
    io::TorqueLog full = read_(l);
    if (full.samples() != logs[l].samples() || full.time_ms != logs[l].time_ms)
      throw Error(paths_[l] + ": changed while cacc-dataset read it");
    logs[l].tau = std::move(full.tau);
  }
  static void release(io::TorqueLog& log) { std::vector<double>().swap(log.tau); }
  /// recording_fingerprint of each log labels() read, in order.
  const std::vector<std::uint64_t>& fingerprints() const noexcept { return fingerprints_; }
  /// Bytes the labels kept and the largest log took in memory while it was read.
  std::size_t bytes() const noexcept { return kept_ + 2 * largest_ * sizeof(double); }

private:
  std::vector<std::string> paths_;
  Read read_;
  std::size_t largest_ = 0, kept_ = 0;
  std::vector<std::uint64_t> fingerprints_;
};

/// Runs f(window index, Engine&) over every window on `threads` threads, one engine per thread
/// (made by make()), a log at a time (its torques loaded for it and released after); reports
/// progress and rethrows the first error.
template <class Make, class F>
void parallel(std::vector<io::TorqueLog>& logs, const LogTorques& torques,
              const std::vector<data::WindowRef>& win, int threads, Make&& make, F&& f) {
  std::vector<std::vector<std::size_t>> of_log(logs.size());
  for (std::size_t i = 0; i < win.size(); ++i) of_log[win[i].log].push_back(i);
  const bool tty = ::isatty(2);
  const std::size_t n = win.size(), step = std::max<std::size_t>(tty ? 500 : n / 10, 1);
  std::size_t done = 0;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const auto& items = of_log[l];
    if (items.empty()) continue;
    torques.load(logs, l);
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        try {
          auto engine = make();
          for (std::size_t k = std::size_t(t); k < items.size(); k += std::size_t(threads)) {
            f(items[k], *engine);
            if (t == 0 && (done + k) % step < std::size_t(threads))
              std::cerr << "  " << done + k + 1 << "/" << n << " windows" << (tty ? "\r" : "\n")
                        << std::flush;
          }
        } catch (...) {
          errors[std::size_t(t)] = std::current_exception();
        }
      });
    for (auto& th : pool) th.join();
    LogTorques::release(logs[l]);
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
    done += items.size();
  }
  std::cerr << "  " << n << "/" << n << " windows\n";
}

void write_thesis(const std::string& dir, std::vector<io::TorqueLog>& logs,
                  const LogTorques& torques, const std::vector<data::WindowRef>& win,
                  const std::vector<std::string>& names, int threads,
                  const data::WindowSpec& spec) {
  const std::size_t classes = names.size();
  fs::create_directories(dir);
  {
    std::ofstream os(dir + "/labels.csv");
    os << "ClassId;Label\n";
    for (std::size_t c = 0; c < classes; ++c) os << c << ";" << names[c] << "\n";
  }
  std::vector<std::string> rel(win.size());
  // A window listed again (--hard-examples) is one image, drawn once, and a row per listing.
  std::vector<bool> drawn_before(win.size(), false);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < win.size(); ++i) {
    const auto& w = win[i];
    rel[i] = w.split == data::Split::train
                 ? "Train/" + std::to_string(w.label) + "/" + file_name(w)
                 : std::string(data::split_name(w.split)) + "/" + file_name(w);
    drawn_before[i] = !seen.insert(rel[i]).second;
    fs::create_directories(fs::path(dir + "/" + rel[i]).parent_path());
  }
  namespace ti = dsp::thesis_image;
  auto make = [] { return std::make_unique<dsp::ThesisTensor>(); };
  parallel(logs, torques, win, threads, make, [&](std::size_t i, dsp::ThesisTensor& t) {
    if (drawn_before[i]) return;
    std::vector<double> buf(std::size_t(spec.length));
    std::vector<float> scratch(t.size());
    data::window_at(logs[win[i].log], win[i].col, win[i].ms, spec, buf);
    t.compute(buf, scratch.data());
    cv::Mat rgba(ti::height, ti::width, CV_8UC4);
    ti::render_rgba(t.indices().data(), rgba.ptr<std::uint8_t>(0));
    image::write_png(dir + "/" + rel[i], rgba);
  });
  for (data::Split s : {data::Split::train, data::Split::test, data::Split::predict}) {
    std::ofstream os(dir + "/" + data::split_name(s) + ".csv");
    os << "Width;Height;ClassId;Path\n";
    for (std::size_t i = 0; i < win.size(); ++i)
      if (win[i].split == s)
        os << ti::width << ";" << ti::height << ";" << int(win[i].label) << ";" << rel[i] << "\n";
  }
  // Meta: one example per class (the first Train window of each).
  fs::create_directories(dir + "/Meta");
  std::ofstream meta(dir + "/Meta.csv");
  meta << "Path;ClassId\n";
  for (std::size_t c = 0; c < classes; ++c)
    for (std::size_t i = 0; i < win.size(); ++i)
      if (win[i].split == data::Split::train && win[i].label == c) {
        const std::string m = "Meta/" + file_name(win[i]);
        fs::copy_file(dir + "/" + rel[i], dir + "/" + m, fs::copy_options::overwrite_existing);
        meta << m << ";" << c << "\n";
        break;
      }
}

/// Tensors of the representation for every window (a whole-arm representation: the columns
/// `arm`, in this order, as channels; else each window's own column).
void fill_tensors(std::vector<io::TorqueLog>& logs, const LogTorques& torques,
                  const std::vector<data::WindowRef>& win, const data::WindowSpec& spec,
                  const std::string& representation, const std::vector<std::size_t>& arm,
                  const dsp::PreprocessParams& p, int threads, std::vector<float>& x) {
  const int J = arm.empty() ? 1 : int(arm.size());
  const auto make = [&] { return dsp::make_window_tensor(representation, p, J); };
  const std::size_t per = make()->elems(), L = std::size_t(spec.length);
  x.resize(win.size() * per);
  parallel(logs, torques, win, threads, make, [&](std::size_t s, dsp::AnyWindowTensor& tensor) {
    std::vector<double> buf(L * std::size_t(J));
    const auto& w = win[s];
    for (std::size_t j = 0; j < std::size_t(J); ++j)
      data::window_at(logs[w.log], arm.empty() ? w.col : arm[j], w.ms, spec,
                      std::span<double>(buf.data() + j * L, L));
    tensor.compute(buf, x.data() + s * per);
  });
}

void write_h5(const std::string& path, std::vector<io::TorqueLog>& logs, const LogTorques& torques,
              const std::vector<std::string>& sources, std::vector<data::WindowRef> win,
              const std::vector<std::string>& names, const dsp::PreprocessParams& p, int threads,
              const std::string& representation, const std::vector<std::size_t>& arm,
              const data::WindowSpec& spec) {
  data::TensorDataset d;
  d.window_lead = spec.lead_ms();
  d.sample_rate_hz = spec.rate_hz();
  d.class_names = names;
  d.preprocess = dsp::to_string(p);
  d.representation = representation;
  d.sources = sources;
  for (const std::size_t c : arm) d.arm_joint_ids.push_back(logs.front().joint_ids[c]);
  const auto probe = dsp::make_window_tensor(representation, p, arm.empty() ? 1 : int(arm.size()));
  d.shape = probe->shape();
  fill_tensors(logs, torques, win, spec, representation, arm, p, threads, d.x);
  for (const auto& w : win) {
    d.y.push_back(w.label);
    d.split.push_back(std::uint8_t(w.split));
    d.joint.push_back(w.joint);
    d.log.push_back(std::int32_t(w.log));
    d.ms.push_back(w.ms);
    d.group.push_back(w.group);
  }
  data::write_tensor_dataset(path, d);
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cacc-dataset: cut torque logs into labelled 100 ms windows at their rate (stride 1 ms, "
      "per joint) "
      "and write them as the thesis's spectrogram dataset or as one HDF5 tensor file"};
  std::vector<std::string> logs_in;
  std::string out, format;
  data::LogDatasetOptions o;
  dsp::PreprocessParams pp;
  bool no_clahe = false, force = false;
  int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  std::string split_by = "block", representation = "thesis";
  cli::LogFlags log_flags;
  app.add_option("--logs,--log", logs_in, "labelled torque logs (docs/log-format.md)")->required();
  app.add_option("--out", out, "output directory (thesis format) or .h5 file")->required();
  app.add_option("--format", format, "thesis | h5 (default: h5 when --out ends in .h5)")
      ->check(CLI::IsMember({"thesis", "h5"}));
  app.add_option("--joints", o.joints, "joint ids to use (default: all)");
  app.add_option("--stride", o.stride_ms, "ms between decision points")
      ->check(cli::integer_range(1, 3600000))
      ->capture_default_str();
  int lead_ms = 50;
  app.add_option("--lead", lead_ms,
                 "ms of each 100 ms window before its decision point (50: centred, as the "
                 "thesis; 90: a causal window for a control loop, labelled 10 ms before its end; "
                 "a whole number of samples at the logs' rate)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  app.add_option("--split-by", split_by, "log | block: what goes whole into one split")
      ->check(CLI::IsMember({"log", "block"}))
      ->capture_default_str();
  app.add_option("--block-ms", o.block_ms, "time block length for --split-by block")
      ->check(cli::integer_range(100, 86400000))
      ->capture_default_str();
  app.add_option("--test-fraction", o.test_fraction, "share of logs/blocks for Test")
      ->check(cli::real_range(0, 1))
      ->capture_default_str();
  app.add_option("--predict-fraction", o.predict_fraction, "share of logs/blocks for Predict")
      ->check(cli::real_range(0, 1))
      ->capture_default_str();
  app.add_flag("--balance", o.balance, "undersample Train to the rarest class");
  app.add_flag("--label-by-link", o.label_by_link,
               "label a collision only on the joints that can feel it (joints up to the link of "
               "its /events entry; columns in chain order)");
  app.add_flag("--label-by-joint", o.label_by_joint,
               "label each joint's windows by the class it feels (/joint_label) and leave out "
               "a joint's windows while an event it does not feel acts");
  app.add_option("--max-per-class", o.max_per_class,
                 "at most this many windows per class and split");
  app.add_option("--seed", o.seed, "seed of the split and the sampling")
      ->check(cli::integer_range(0))
      ->capture_default_str();
  app.add_option("--clahe-clip", pp.clip_limit, "CLAHE clip limit (h5 format)")
      ->check(cli::non_negative_real())
      ->capture_default_str();
  app.add_option("--clahe-tiles", pp.tiles, "CLAHE tiles per side (h5 format)")
      ->check(cli::integer_range(1, 1024))
      ->capture_default_str();
  app.add_flag("--no-clahe", no_clahe, "resize only (h5 format)");
  std::string taper = "auto";
  app.add_option("--taper", taper,
                 "the profile representations' taper: nfft (matplotlib's 256-point Hann, what "
                 "the shipped 1 kHz models read), window (a Hann over the window's own samples) "
                 "or auto: window below 1 kHz, where the 256-point Hann's first points leave a "
                 "short window nearly all zero, else nfft")
      ->check(CLI::IsMember({"auto", "nfft", "window"}))
      ->capture_default_str();
  app.add_option(
         "--representation", representation,
         dsp::representation_names() +
             " (h5 format; multi_joint and the profile_arm ones: one window of all the joints "
             "per decision point; docs/dataset-format.md)")
      ->check(CLI::IsMember(dsp::representation_list()))
      ->capture_default_str();
  app.add_option("--threads", threads, "threads (default: the cores)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  double max_memory_mb = 0;
  app.add_option("--max-memory-mb", max_memory_mb,
                 "refuse a dataset estimated to need more memory than this (default: the "
                 "machine's)")
      ->check(cli::non_negative_real());
  std::string hard_examples;
  app.add_option("--hard-examples", hard_examples,
                 "add these windows to Train again (cacc-mine's list of a model's false alarms "
                 "and missed collisions on some of these logs), --hard-repeat times each");
  app.add_option("--hard-repeat", o.extra_repeat, "times each hard example is added")
      ->check(cli::integer_range(1, 1000))
      ->capture_default_str();
  app.add_flag("--force", force, "replace an existing output");
  log_flags.add(app);
  app.footer("Example:\n  cacc-dataset --logs sim1.h5 sim2.h5 --out ds.h5 --representation "
             "profile_arm_detrend --lead 90");
  cacc::cli::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    o.split_by_log = split_by == "log";
    pp.clahe = !no_clahe;
    dsp::check_preprocess(pp, "--clahe-tiles/--clahe-clip");
    if (format.empty()) format = fs::path(out).extension() == ".h5" ? "h5" : "thesis";
    if (representation != "thesis" && format == "thesis")
      throw Error("--representation " + representation +
                  " needs the h5 format (the thesis format is its images)");
    o.whole_arm = dsp::whole_arm_representation(representation);
    if (fs::exists(out) && !force) throw Error(out + " exists (use --force to replace it)");
    // What --force would replace is checked now, not after the work: never a directory cacc did
    // not write, never an input.
    io::check_output(out, format == "thesis");
    io::check_not_input(out, "--out", logs_in);
    if (!hard_examples.empty()) { // each listed log must be one of --logs
      std::map<std::string, std::size_t> index;
      for (std::size_t l = 0; l < logs_in.size(); ++l)
        index.emplace(fs::weakly_canonical(logs_in[l]).string(), l);
      for (const auto& h : data::read_hard_examples(hard_examples)) {
        const auto it = index.find(fs::weakly_canonical(h.log).string());
        if (it == index.end()) throw Error(hard_examples + ": " + h.log + " is not one of --logs");
        o.extra.push_back({it->second, h.ms, h.joint});
      }
    }
    // Windows of 100 ms at the logs' own rate (all of them at the first one's).
    std::vector<io::TorqueLog> logs;
    log_flags.options.joint_state = false; // /q and /qd: no window is cut from them
    LogTorques torques(logs_in, [&](std::size_t l) {
      return l == 0 ? log_flags.read_any_rate(logs_in[l])
                    : log_flags.read(logs_in[l], o.spec.rate_hz(), "the first log's");
    });
    for (std::size_t l = 0; l < logs_in.size(); ++l) {
      logs.push_back(torques.labels(l));
      if (l == 0) {
        o.spec = data::window_spec_at(logs.front().sample_rate_hz, lead_ms, logs_in.front());
        pp.taper = taper == "window" || (taper == "auto" && o.spec.period_ms > 1)
                       ? dsp::Taper::window
                       : dsp::Taper::nfft;
      }
      if (logs_in.size() > 1 && ::isatty(2))
        std::cerr << "  read " << l + 1 << "/" << logs_in.size() << " logs\r" << std::flush;
    }
    if (logs_in.size() > 1 && ::isatty(2)) std::cerr << "\n";
    data::check_distinct_recordings(torques.fingerprints(), logs_in, "--logs");
    if (format == "thesis" && o.spec.period_ms != 1)
      throw Error(logs_in.front() + ": sampled at " + data::rate_str(o.spec.rate_hz()) +
                  "; the thesis format's images carry no rate and are 1 kHz windows (write the "
                  "h5 format, or resample: cacc-convert --resample-hz 1000)");
    std::size_t extra_left_out = 0;
    const auto win = data::enumerate_windows(logs, o, &extra_left_out);
    std::vector<std::size_t> arm; // a whole-arm window's columns
    if (o.whole_arm) {
      for (const auto& l : logs)
        if (l.joint_ids != logs.front().joint_ids)
          throw Error("whole-arm windows need logs with the same joints");
      if (o.joints.empty())
        for (std::size_t c = 0; c < logs.front().joints(); ++c) arm.push_back(c);
      else
        for (int j : o.joints) arm.push_back(logs.front().column(j));
    }
    if (win.empty()) throw Error("no windows: the logs are shorter than one window");
    const ClassSet cs = logs.front().classes; // (the same for every log: enumerate_windows)
    std::size_t classes = cs == ClassSet::two ? 2 : 3, counts[3][4] = {};
    for (const auto& w : win)
      classes = std::max<std::size_t>(classes, w.label + 1u),
      ++counts[std::size_t(w.split)][w.label];
    const std::vector<std::string> names = dataset_classes(cs, classes);
    for (std::size_t c = 0; c < classes; ++c)
      if (counts[0][c] == 0)
        throw Error("class " + std::to_string(c) + " (" + names[c] +
                    ") has no Train windows: add logs or change the split");

    { // the memory it will take, before any of it is taken: the h5 format's tensors are
      // written at once; the thesis format writes each window's image as it is made
      const std::size_t per =
          format == "h5"
              ? dsp::make_window_tensor(representation, pp, arm.empty() ? 1 : int(arm.size()))
                    ->elems()
              : 0;
      const double need =
          double(win.size()) * double(per * sizeof(float) + sizeof(data::WindowRef) + 32) +
          double(torques.bytes());
      if (const auto over = train::memory_excess(need, max_memory_mb))
        throw Error(std::to_string(win.size()) + " windows of " + representation + " need about " +
                    train::memory_text(need) + " of memory, more than " + *over +
                    " (fewer logs, --max-per-class, a larger --stride, or --format thesis)");
    }
    if (format == "h5")
      io::write_atomically(out, [&](const std::string& tmp) {
        write_h5(tmp, logs, torques, logs_in, win, names, pp, threads, representation, arm, o.spec);
      });
    else
      io::write_directory_atomically(out, [&](const std::string& tmp) {
        write_thesis(tmp, logs, torques, win, names, threads, o.spec);
      });
    std::cout << "wrote " << out << " (" << format << "): " << win.size() << " windows\n";
    if (!hard_examples.empty())
      std::cout << "  hard examples: " << o.extra.size() << " listed, " << extra_left_out
                << " outside Train left out, the rest added " << o.extra_repeat << " times\n";
    for (data::Split s : {data::Split::train, data::Split::test, data::Split::predict}) {
      std::cout << "  " << data::split_name(s) << ":";
      for (std::size_t c = 0; c < classes; ++c)
        std::cout << " " << names[c] << " " << counts[std::size_t(s)][c]
                  << (c + 1 < classes ? "," : "");
      std::cout << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "cacc-dataset: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
