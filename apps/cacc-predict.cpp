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
#include "cacc/data/windows.hpp"
#include "cacc/registry/loops.hpp"
#include "cacc/registry/networks.hpp"
#include "cacc/sim/simulator.hpp"
#include "common/default_model.hpp"
#include "common/flags.hpp"
#include "common/log_options.hpp"
#include "predict/modes.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

namespace fs = std::filesystem;
using namespace cacc;
using namespace cacc::apps::predict;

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
      // The built-in sample: a simulated log (seed 1, the calibrated sensing model; the default
      // model was trained and calibrated on other seeds, docs/default-model.md).
      const io::TorqueLog log = sim::simulate({.seed = 1, .duration_s = sample_seconds});
      if (!json)
        std::cout << "no --input: the built-in sample log (simulated, seed 1, "
                  << log.samples() / 1000.0 << " s)\n";
      if (!windowed) return predict_loop(c, *model_loop, log, "the built-in sample log");
      const auto [first, last] = data::window_range(log, spec);
      if (!q.joint) q.joint = data::loudest_joint(log);
      if (!q.start) q.start = first;
      if (!q.end) q.end = last + 1;
      return predict_log(c, log, "the built-in sample log", q);
    }
    if (fs::is_directory(input) || fs::path(input).extension() == ".png")
      return predict_images(c, input, split);
    if (!fs::exists(input)) throw Error(input + ": no such file or directory");
    if (to_loop) // (at the model's rate, checked there)
      return predict_loop(c, *model_loop, log_flags.read_any_rate(input), input);
    if (q.start && q.end) // only the samples the range's windows hold are read
      log_flags.options.start_ms = *q.start - spec.lead_ms(),
      log_flags.options.end_ms = *q.end + spec.tail_ms() + spec.period_ms;
    return predict_log(c, log_flags.read_any_rate(input), input, q); // the model's rate, checked
  } catch (const std::exception& e) {
    std::cerr << "cacc-predict: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
}
