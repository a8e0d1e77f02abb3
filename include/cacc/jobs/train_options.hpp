#pragma once
/// \file
/// A training run's inputs, independent of the network: the samples in memory and what to do
/// with them (cacc-train's flags, typed; net_ops.hpp: the network-dependent part of a run;
/// train_run.hpp: the run).
#include "cacc/core/shape.hpp"
#include "cacc/core/weights.hpp"
#include "cacc/dsp/preprocess.hpp"
#include "cacc/dsp/profile.hpp"
#include "cacc/image/augment.hpp"
#include "cacc/realtime/recipe.hpp"
#include "cacc/train/fit.hpp"
#include "cacc/train/optimiser.hpp"

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace cacc::jobs {

struct TrainData {
  std::vector<float> x;
  std::vector<std::uint8_t> y;
  std::vector<std::int64_t> group; ///< whole groups go to one side of any split
  std::vector<int> joint;          ///< each sample's joint (-1: unknown), for leave-one-joint-out
  DynShape shape;
  std::string source;
  /// How the samples were made (representation, preprocessing, window, classes): what the
  /// trained model records.
  ModelRecipe recipe;
};

struct TrainArgs {
  std::string model, log_dir, command, checkpoint;
  /// Where the model file is written when a step that completes it follows (cacc-train
  /// --validation-logs: the operating point), moved to `model` only once that step succeeds;
  /// empty: `model` itself.
  std::string staged_model;
  /// What early stopping watches: loss | val_loss | val_accuracy; empty (the default): val_loss,
  /// as Keras users expect, or loss for a fit without validation samples (a small fold).
  std::string monitor;
  std::string result;  ///< JSON outcome (cacc-tune's trial protocol), empty: none
  double dropout = -1; ///< one rate for every Dropout layer, < 0: each layer's own
  bool resume = false;
  train::OptimiserConfig optimiser;
  int batch_size = 32, epochs = 200, patience = 3, kfold = 0, threads = 2;
  std::size_t precise_batchnorm = train::FitOptions{}.precise_batchnorm; ///< samples; 0: Keras'
  double validation_fraction = 0.2, ema = 0.99, label_smoothing = 0, batchnorm_momentum = 0.99;
  std::uint64_t seed = 1;
  std::string init; ///< --init: the model whose weights training starts from
  std::vector<Weights>
      init_weights;         ///< its members' weights (every fold and the final model start
                            ///< there; ensemble member m from init member m mod their count)
  int ensemble = 1;         ///< networks trained per model (and per fold), probabilities averaged
  double max_memory_mb = 0; ///< refuse a run estimated above it (0: the machine's memory)
  bool class_weights = true, random_folds = false, augment = false, cv_only = false;
  bool ema_warmup = false;                  ///< --ema-warmup
  bool leave_one_joint_out = false;         ///< also cross-validate with one fold per joint
  bool leave_pair_out = false;              ///< ... per (joint, class) pair
  bool leave_one_run_out = false;           ///< ... per group (run or log block)
  image::Augment augmentation;              ///< for images
  dsp::ProfileAugment profile_augmentation; ///< for spectrum profiles
  /// Where the run says what it does (Keras-like progress, folds, the outcome); nullptr: silent.
  std::FILE* out = stdout;
};

/// What cacc-train trains on a thesis-format directory when --net is not given: the recipe that
/// validated best on the thesis data (docs/models.md, "The default recipe"). Each part applies
/// only where its own flag is not given; `--init none` keeps the recipe without its start,
/// `--no-augment` without augmentation.
struct DefaultRecipe {
  std::string net;                 ///< a TrainNet's name
  int epochs = 0, ensemble = 1;    ///< --epochs, --ensemble
  bool augment = false;            ///< --augment
  std::string (*init)() = nullptr; ///< the shipped model it fine-tunes (--init), nullptr: none

  /// Which flags were given: the recipe fills in the others.
  struct Given {
    bool epochs = false, ensemble = false, augment = false, init = false;
  };
  /// `a` with the recipe where `given` says no flag was; returns the network's name.
  std::string apply(TrainArgs& a, const Given& given) const {
    if (!given.epochs) a.epochs = epochs;
    if (!given.ensemble) a.ensemble = ensemble;
    if (!given.augment) a.augment = augment;
    if (!given.init && init) a.init = init();
    return net;
  }
};

} // namespace cacc::jobs
