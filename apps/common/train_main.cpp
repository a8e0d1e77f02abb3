// cacc-train's command line, shared by cacc-train and the trial trainers that cacc-tune compiles
// (one per candidate network): the flags into jobs::TrainArgs, then the library's run
// (cacc/jobs/train_run.hpp) on the samples it loads (cacc/jobs/train_data.hpp). This is the one
// translation unit of the training programs that compiles the run.
#include "train_main.hpp"

#include "cacc/codegen/model_header.hpp"
#include "cacc/eval/detection.hpp"
#include "cacc/io/log_file.hpp"
#include "cacc/jobs/train_data.hpp"
#include "cacc/jobs/train_logs.hpp"
#include "cacc/jobs/train_run.hpp"
#include "flags.hpp"

#include "cacc/io/atomic.hpp"
#include "cacc/realtime/recipe.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>

namespace cacc::apps {

using namespace cacc::jobs;

int train_main(int argc, char** argv, std::span<const TrainNet> nets, const std::string& about,
               const DefaultRecipe* thesis_recipe, CalibrateFn calibrate) {
  if (nets.empty()) throw Error("train_main: no network compiled in");
  CLI::App app{about};
  TrainArgs a;
  std::string dataset, format, net = nets.front().name, optimiser = "adam", result;
  bool measure_latency = false;
  double lr = 0;
  dsp::PreprocessParams pp;
  bool no_clahe = false, no_class_weights = false;
  app.add_option("--dataset", dataset,
                 "dataset directory (thesis format) or .h5 tensor file (required)");
  app.add_option("--format", format, "thesis | h5 (default: by --dataset)")
      ->check(CLI::IsMember({"thesis", "h5"}));
  std::vector<std::string> train_logs, validation_logs;
  double max_alarms = 0.2;
  int window_ms = 100;
  app.add_option("--window-ms", window_ms,
                 "with --logs: the window's length in ms (8 to 128 samples at the logs' rate), "
                 "its decision point its last sample")
      ->check(integer_range(1, 100000))
      ->capture_default_str();
  app.add_option("--logs", train_logs,
                 "train on these labelled torque logs instead of a dataset (docs/real-robot.md): "
                 "whole-arm windows at their rate, joints and classes, validation on whole logs "
                 "held out of them; default --net profile_arm_detrend --epochs 40 --monitor "
                 "val_loss --patience 8 --ensemble 3");
  app.add_option("--validation-logs", validation_logs,
                 "with --logs: labelled logs of other recordings on which the operating point "
                 "is chosen (cacc-calibrate's rule) and written into the model");
  app.add_option("--max-false-alarms-per-min", max_alarms,
                 "with --validation-logs: false Collision alarms a minute at most")
      ->check(real_range(0, 1e6))
      ->capture_default_str();
  auto* model_opt =
      app.add_option("--model", a.model, "output model file (HDF5, docs/model-format.md)");
  std::vector<std::string> names;
  std::string net_help = "network:";
  for (const auto& n : nets) {
    const bool again = std::find(names.begin(), names.end(), n.name) != names.end();
    if (!again)
      names.push_back(n.name), net_help += " " + n.name + " (" + n.type;
    else
      net_help.pop_back(), net_help += ", " + n.type; // a family: by the dataset's shape
    net_help += ")";
  }
  if (thesis_recipe)
    net_help += "; default on a thesis-format directory: the default recipe (--net " +
                thesis_recipe->net + " --epochs " + std::to_string(thesis_recipe->epochs) +
                " --ensemble " + std::to_string(thesis_recipe->ensemble) +
                (thesis_recipe->augment ? " --augment" : "") +
                (thesis_recipe->init ? " --init, a shipped pre-trained model" : "") +
                ", each where its flag is not given), else " + net;
  auto* net_opt =
      app.add_option("--net", net, net_help)->check(CLI::IsMember(names))->capture_default_str();
  app.add_option("--inner-optimiser,--inner_optimiser", optimiser, "adam | sgd | rms")
      ->check(CLI::IsMember({"adam", "sgd", "rms", "rmsprop"}))
      ->capture_default_str();
  app.add_option("--learning-rate,--learning_rate", lr,
                 "learning rate (default: Keras' for the optimiser)")
      ->check(positive_real());
  app.add_option("--momentum", a.optimiser.momentum, "SGD momentum")
      ->check(real_range(0, 0.9999))
      ->capture_default_str();
  app.add_flag("--nesterov", a.optimiser.nesterov, "SGD with Nesterov momentum");
  double weight_decay = 0;
  app.add_option("--weight-decay", weight_decay, "decoupled weight decay on kernels (AdamW)")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--ema", a.ema,
                 "validate and keep a moving average of the weights with this momentum (0: off); "
                 "it steadies BatchNorm nets on small correlated data (grouped CV: 0.83 +- 0.08 "
                 "against 0.73 +- 0.20 without, thesis data)")
      ->check(real_range(0, 0.99999))
      ->capture_default_str();
  app.add_flag("--ema-warmup", a.ema_warmup,
               "warm the moving average up as TensorFlow's ExponentialMovingAverage does: step t "
               "averages with min(--ema, (1 + t) / (10 + t)), so that a short run validates the "
               "weights it trained (0.99 over 70 steps keeps half the initialisation)");
  app.add_option("--dropout", a.dropout,
                 "one dropout rate for every Dropout layer (default: each layer's own)")
      ->check(real_range(0, 0.95));
  app.add_option("--label-smoothing", a.label_smoothing, "Keras' label smoothing")
      ->check(real_range(0, 0.5))
      ->capture_default_str();
  app.add_option("--batchnorm-momentum", a.batchnorm_momentum,
                 "momentum of BatchNorm's moving statistics")
      ->check(real_range(0, 0.9999))
      ->capture_default_str();
  app.add_option("--precise-batchnorm", a.precise_batchnorm,
                 "before every validation and before the model is kept, re-estimate BatchNorm's "
                 "statistics as the average over this many training samples (0: Keras' moving "
                 "averages, which after a short run still hold mostly their starting values)")
      ->check(integer_range(0, 1 << 30))
      ->capture_default_str();
  app.add_option("--batch-size", a.batch_size, "mini-batch size")
      ->check(integer_range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--max-memory-mb", a.max_memory_mb,
                 "refuse to start when the run's estimated peak memory (network, batch, threads "
                 "and data) is above this many MB (default 0: this machine's memory; cacc-tune "
                 "gives each trial its share of the node)")
      ->check(real_range(0, 1e9))
      ->capture_default_str();
  auto* epochs_opt = app.add_option("--epochs", a.epochs, "at most this many epochs")
                         ->check(integer_range(1, 1000000))
                         ->capture_default_str();
  app.add_option("--patience", a.patience, "early stopping patience (0: off)")
      ->check(integer_range(0, 1000000))
      ->capture_default_str();
  auto* monitor_opt =
      app.add_option("--monitor", a.monitor,
                     "loss | val_loss | val_accuracy (default: val_loss, as Keras users expect; "
                     "loss without a validation split and for the thesis-format default recipe, "
                     "whose figures were measured so)")
          ->check(CLI::IsMember({"loss", "val_loss", "val_accuracy"}));
  auto* patience_opt = app.get_option("--patience");
  app.add_option("--validation-fraction", a.validation_fraction,
                 "share of groups held out for validation")
      ->check(real_range(0, 0.5))
      ->capture_default_str();
  app.add_option("--kfold", a.kfold, "also cross-validate with k grouped folds (0: no; k >= 2)")
      ->check(integer_range(0, 1000))
      ->capture_default_str();
  app.add_flag("--leave-one-joint-out", a.leave_one_joint_out,
               "also cross-validate with one fold per joint (a fold holds one joint's windows)");
  std::vector<std::string> cv;
  app.add_option(
         "--cv", cv,
         "also cross-validate: leave-pair-out (one fold per (joint, class) pair: a class on "
         "a joint never seen in training), leave-one-run-out (one fold per run), "
         "leave-one-joint-out; more than one may be given")
      ->check(CLI::IsMember({"leave-pair-out", "leave-one-run-out", "leave-one-joint-out"}));
  app.add_flag("--cv-only", a.cv_only, "only cross-validate (--kfold, --cv): train no model");
  app.add_flag("--random-folds", a.random_folds,
               "k-fold over random windows, as the thesis did (leaks)");
  auto* augment_opt =
      app.add_flag("--augment,!--no-augment", a.augment,
                   "augment training batches: images as the thesis did (rotation, zoom, shift, "
                   "shear), spectrum profiles by stretch, bin shift and noise (--no-augment: "
                   "not, also where the default recipe would)");
  app.add_option("--rotation", a.augmentation.rotation_deg, "augmentation rotation, degrees")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--zoom", a.augmentation.zoom, "augmentation zoom")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--shift", a.augmentation.shift, "augmentation width/height shift")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--shear", a.augmentation.shear, "augmentation shear")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--stretch", a.profile_augmentation.stretch,
                 "profile augmentation: frequency stretch about 0 Hz, +- this fraction")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--bin-shift", a.profile_augmentation.shift,
                 "profile augmentation: frequency shift, +- this many bins")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--noise", a.profile_augmentation.noise,
                 "profile augmentation: Gaussian noise of this sd")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_flag("--no-class-weights", no_class_weights,
               "do not weight classes by max count / count");
  app.add_option("--clahe-clip", pp.clip_limit, "CLAHE clip limit (thesis-format images)")
      ->check(non_negative_real())
      ->capture_default_str();
  app.add_option("--clahe-tiles", pp.tiles, "CLAHE tiles per side")
      ->check(integer_range(1, 1024))
      ->capture_default_str();
  app.add_flag("--no-clahe", no_clahe, "resize only");
  bool no_cache = false;
  app.add_flag("--no-cache", no_cache,
               "decode a thesis-format dataset's images again, without reading or writing the "
               "decoded-input cache ($CACC_CACHE_DIR, else ~/.cache/cacc)");
  app.add_option("--seed", a.seed, "random seed")->check(integer_range(0))->capture_default_str();
  threads_flag(app, a.threads, "threads of training and prediction");
  app.add_option("--log-dir", a.log_dir, "directory for the history (CSV and PNG)");
  auto* init_opt = app.add_option(
      "--init", a.init,
      "start from this model's weights instead of a random initialisation (the same --net, "
      "representation and preprocessing; e.g. pre-trained on simulated logs, fine-tuned here; "
      "ensemble member m from its member m mod its size); every cross-validation fold starts "
      "there too; none: a random initialisation");
  auto* ensemble_opt =
      app.add_option("--ensemble", a.ensemble,
                     "train this many networks (seeds S, S+1000, ...) and save them as one model "
                     "whose class probabilities are their mean; every cross-validation fold trains "
                     "as many")
          ->check(integer_range(1, io::max_ensemble))
          ->capture_default_str();
  app.add_option("--checkpoint", a.checkpoint, "write the training state here after every epoch");
  app.add_flag("--resume", a.resume, "continue from --checkpoint (same data, network and seed)");
  app.add_option("--result", a.result,
                 "also write the run's outcome as JSON here (what cacc-tune reads)");
  std::string export_header, ns = "cacc_model";
  app.add_option("--export-header", export_header,
                 "only write the --model file as a compile-time header (as cacc-export)");
  app.add_option("--namespace", ns, "namespace of --export-header's names")->capture_default_str();
  std::string predict_split, predictions = "predictions";
  app.add_option("--predict-split", predict_split,
                 "only classify this split of --dataset with --model (Train | Test | Predict)")
      ->check(CLI::IsMember({"Train", "Test", "Predict"}));
  app.add_option("--predictions", predictions,
                 "output directory of --predict-split (predictions.csv, summary.txt)")
      ->capture_default_str();
  bool check_flags = false;
  app.add_flag("--check-flags", check_flags,
               "only check the flags (what cacc-tune does before it compiles a candidate)");
  app.add_flag("--measure-latency", measure_latency,
               "only measure the network's batch-1 inference latency and print it");
  {
    std::string name = argv[0] ? argv[0] : "cacc-train";
    name = name.substr(name.rfind('/') + 1);
    app.footer("Example:\n  " + name + " --dataset ../shared/thesis-data --model m.h5 --seed 1");
  }
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  if (format.empty() && !dataset.empty())
    format = std::filesystem::is_regular_file(dataset) ? "h5" : "thesis";
  const bool from_logs = !train_logs.empty();
  // The default recipe: a thesis-format directory, no --net, and training (not a lookup).
  const bool recipe = thesis_recipe && net_opt->count() == 0 && format == "thesis" &&
                      !measure_latency && export_header.empty() && predict_split.empty();
  if (monitor_opt->count() == 0 && recipe) a.monitor = "loss"; // (else val_loss where it can)
  if (from_logs) { // the whole-arm recipe for a robot's own logs (docs/real-robot.md)
    if (net_opt->count() == 0) net = "profile_arm_detrend";
    if (epochs_opt->count() == 0) a.epochs = 40;
    if (patience_opt->count() == 0) a.patience = 8;
    if (ensemble_opt->count() == 0) a.ensemble = 3;
  }
  DefaultRecipe::Given given{.epochs = epochs_opt->count() > 0,
                             .ensemble = ensemble_opt->count() > 0,
                             .augment = augment_opt->count() > 0,
                             .init = init_opt->count() > 0};
  // A lookup of a model file (--predict-split, --export-header) with no --net: the compiled
  // network it fits (a model of the default recipe is a ProfileNet). A file that fits none is
  // refused by the loader below, naming it.
  const TrainNet* of_model = nullptr; // the network a model file given fits
  if (net_opt->count() == 0 && (!predict_split.empty() || !export_header.empty()) &&
      std::filesystem::is_regular_file(a.model)) {
    try {
      const std::string topology = io::read_model_info(a.model).topology;
      for (const auto& n : nets)
        if (n.ops().topology.str() == topology) net = n.name, of_model = &n;
    } catch (const std::exception&) {
    }
  }
  try {
    if (recipe) net = thesis_recipe->apply(a, given); // (its --init: the shipped model's path)
    if (a.init == "none") a.init.clear();
    if (recipe)
      std::printf("the default recipe for a thesis-format directory: --net %s --epochs %d "
                  "--ensemble %d%s%s%s\n",
                  net.c_str(), a.epochs, a.ensemble, a.augment ? " --augment" : "",
                  a.init.empty() ? "" : " --init ", a.init.c_str());
    const TrainNet* chosen = of_model && of_model->name == net
                                 ? of_model
                                 : &*std::find_if(nets.begin(), nets.end(),
                                                  [&](const TrainNet& n) { return n.name == net; });
    NetOps ops = chosen->ops();
    if (measure_latency) {
      const auto l = inference_latency(ops);
      std::printf("latency_us median=%.2f p99=%.2f\n", l.median_us, l.p99_us);
      return 0;
    }
    if (!export_header.empty()) {
      if (a.model.empty()) throw Error("--export-header needs --model M.h5");
      const io::Model m = io::load_model(a.model, ops.topology);
      codegen::write_model_header(a.model, m, recipe_of(m.info.metadata, m.info.classes, a.model),
                                  ops.topology, chosen->type, chosen->name, ns, export_header);
      std::printf("wrote %s (%s)\n", export_header.c_str(), chosen->type.c_str());
      return 0;
    }
    if (from_logs && !dataset.empty()) throw Error("--logs or --dataset, not both");
    if (!from_logs && !validation_logs.empty())
      throw Error("--validation-logs needs --logs (cacc-calibrate chooses a dataset-trained "
                  "model's operating point)");
    if (dataset.empty() && !from_logs) throw Error("--dataset (or --logs) is required");
    if (train_logs.size() == 1 && a.validation_fraction > 0)
      throw Error("--logs: one log, and the validation part holds out whole logs: give two or "
                  "more, or --validation-fraction 0 to train on all of it without validation");
    for (int i = 0; i < argc; ++i) a.command += (i ? " " : "") + std::string(argv[i]);
    a.optimiser = [&] {
      auto c = train::OptimiserConfig::keras(train::OptimiserConfig::parse(optimiser));
      c.momentum = a.optimiser.momentum, c.nesterov = a.optimiser.nesterov;
      if (lr > 0) c.learning_rate = lr;
      c.weight_decay = weight_decay;
      return c;
    }();
    a.class_weights = !no_class_weights;
    if (a.kfold == 1) throw Error("--kfold 1: cross-validation needs k >= 2 folds (0: none)");
    for (const auto& c : cv) {
      a.leave_pair_out |= c == "leave-pair-out";
      a.leave_one_run_out |= c == "leave-one-run-out";
      a.leave_one_joint_out |= c == "leave-one-joint-out";
    }
    if (a.cv_only && a.kfold < 2 && !a.leave_one_joint_out && !a.leave_pair_out &&
        !a.leave_one_run_out)
      throw Error("--cv-only needs --kfold K (K >= 2) or --cv");
    if (!a.cv_only && model_opt->count() == 0 && !check_flags) throw Error("--model is required");
    if (a.resume && a.checkpoint.empty()) throw Error("--resume needs --checkpoint FILE");
    if (a.ensemble > 1 && !a.checkpoint.empty())
      throw Error("--checkpoint holds one network's training: it cannot be used with --ensemble " +
                  std::to_string(a.ensemble));
    pp.clahe = !no_clahe;
    dsp::check_preprocess(pp, "--clahe-tiles/--clahe-clip");
    if (check_flags) {
      std::printf("flags ok\n");
      return 0;
    }
    const auto cache = data::InputCache::standard(!no_cache);
    if (!predict_split.empty()) {
      if (a.model.empty()) throw Error("--predict-split needs --model M.h5");
      const io::Model m = io::load_model(a.model, ops.topology);
      const ModelRecipe recipe = recipe_of(m.info.metadata, m.info.classes, a.model);
      // the model's own preprocessing for images
      const TrainData d =
          load_split(dataset, format, predict_split, recipe.preprocess, ops.topology.input, cache);
      if (d.y.empty()) throw Error(dataset + ": split " + predict_split + " has no samples");
      if (d.shape != ops.topology.input)
        throw Error(dataset + ": samples of " + d.shape.str() + ", the network takes " +
                    ops.topology.input.str());
      const auto members = m.all();
      write_predictions(predictions, m, d, predict_probabilities(ops, members, d.x, a.threads));
      return 0;
    }
    // Every output can be written, checked before any data is read or any epoch runs.
    for (const std::string* p : {&a.model, &a.result, &a.checkpoint})
      if (!p->empty() && !(p == &a.checkpoint && a.resume)) io::check_writable(*p);
    // With --validation-logs the model is finished only with its operating point: until then it
    // is M.uncalibrated.h5, and a run whose calibration fails leaves an earlier M.h5 as it was.
    if (!validation_logs.empty() && !a.model.empty()) {
      if (!calibrate) throw Error("--validation-logs: this program has no real-time loop");
      a.staged_model = model_stem(a.model) + ".uncalibrated.h5";
      io::check_writable(a.staged_model);
    }
    // --init of a model of another network is refused before the data is read.
    if (!a.init.empty()) {
      const std::string topology = io::read_model_info(a.init).topology;
      if (std::none_of(nets.begin(), nets.end(), [&](const TrainNet& n) {
            return n.name == net && n.ops().topology.str() == topology;
          }))
        (void)io::load_model(a.init, ops.topology); // throws, naming the file
    }
    std::vector<TorqueLog> val_logs;
    TrainData d;
    if (from_logs) {
      std::vector<TorqueLog> logs;
      for (const auto& p : train_logs) {
        std::printf("reading %s\n", p.c_str()), std::fflush(stdout);
        logs.push_back(io::read_log(p));
      }
      data::check_distinct_recordings(
          [&] {
            std::vector<std::uint64_t> f;
            for (const auto& l : logs) f.push_back(data::recording_fingerprint(l));
            return f;
          }(),
          train_logs, "--logs");
      for (const auto& p : validation_logs) {
        val_logs.push_back(io::read_log(p));
        const TorqueLog& v = val_logs.back();
        check_same_arm(v, p, logs.front(), train_logs.front(), "calibration");
        const auto fp = data::recording_fingerprint(v);
        for (std::size_t l = 0; l < logs.size(); ++l)
          if (data::recording_fingerprint(logs[l]) == fp)
            throw Error("--validation-logs: " + p + " holds the same recording as " +
                        train_logs[l] + ": the operating point would be chosen on training data");
      }
      // The operating point is chosen on collisions: logs without one are refused before the
      // training, not after it.
      if (!val_logs.empty() && std::none_of(val_logs.begin(), val_logs.end(), [](const auto& v) {
            return std::any_of(v.label.begin(), v.label.end(),
                               [](auto y) { return eval::is_collision(y); });
          }))
        throw Error(
            "--validation-logs: " +
            (validation_logs.size() == 1
                 ? validation_logs.front() + " holds no"
                 : "none of the " + std::to_string(validation_logs.size()) + " logs holds a") +
            " labelled collision: the operating point is chosen on them");
      LogWindows w;
      w.threads = a.threads, w.seed = a.seed, w.window_ms = window_ms;
      w.representation = net == "profile_arm" ? "profile_arm" : "profile_arm_detrend";
      { // a network for this arm and class set, before the windows are cut
        const TorqueLog& l = logs.front();
        const auto shape = dsp::make_window_tensor(w.representation, {}, int(l.joints()))->shape();
        const std::size_t classes = class_names(l.classes).size();
        if (!family_member(nets, net, shape, classes))
          throw Error("--logs: " + std::to_string(l.joints()) + " joints, " +
                      class_set_name(l.classes) + " classes (" + shape.str() +
                      " windows): no --net " + net + " compiled into this program takes them (" +
                      family_members(nets, net) +
                      "); another arm is one line in include/cacc/registry/catalogue.hpp "
                      "(docs/real-robot.md)");
      }
      d = log_windows(logs, train_logs, w);
    } else {
      d = load_split(dataset, format, "Train", pp, ops.topology.input, cache);
    }
    if (d.y.empty()) throw Error(dataset + ": no Train samples");
    // --net names a family: its member for the dataset's joints and classes (profile_arm_detrend
    // for 6 or 7 joints, two classes or three).
    if (const TrainNet* fits = family_member(nets, net, d.shape, d.recipe.classes.size()))
      chosen = fits, ops = chosen->ops();
    ModelRecipe init_recipe;
    if (!a.init.empty()) {
      io::Model m = io::load_model(a.init, ops.topology); // names the file on a mismatch
      init_recipe = recipe_of(m.info.metadata, m.info.classes, a.init);
      a.init_weights = m.all();
    }
    if (!a.init_weights
             .empty()) { // what the weights were trained on must be what they are tuned on
      const std::string& rep = init_recipe.representation;
      if (rep != d.recipe.representation)
        throw Error("--init " + a.init + ": trained on '" + rep + "' inputs, the dataset's are '" +
                    d.recipe.representation + "'");
      if (format == "thesis" && rep == "thesis" &&
          dsp::to_string(init_recipe.preprocess) != dsp::to_string(pp))
        throw Error("--init " + a.init + ": its images were preprocessed with " +
                    dsp::to_string(init_recipe.preprocess) + ", this run's with " +
                    dsp::to_string(pp));
    }
    run_training(a, d, ops);
    if (!a.staged_model.empty()) {
      std::printf("choosing the operating point on %zu validation logs\n", val_logs.size());
      std::fflush(stdout);
      try {
        calibrate(a.staged_model, std::move(val_logs), validation_logs, max_alarms);
      } catch (const std::exception& e) {
        throw Error(cli::what(e) + "; the trained model is kept as " + a.staged_model +
                    ", without an operating point (cacc-calibrate --model " + a.staged_model +
                    " chooses one at another --max-false-alarms-per-min), and " + a.model +
                    " was not written");
      }
      std::filesystem::rename(a.staged_model, a.model);
      std::printf("wrote the model with its operating point: %s\n", a.model.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << std::filesystem::path(argv[0]).filename().string()
              << ": error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
}

} // namespace cacc::apps
