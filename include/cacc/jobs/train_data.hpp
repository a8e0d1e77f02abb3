#pragma once
/// \file
/// A training run's samples in memory (TrainData) from a dataset: a thesis-format directory (its
/// images preprocessed, or each image's spectrum profile for a profile network) or an HDF5 tensor
/// file (docs/dataset-format.md); and a model's predictions on one of its splits, written out.
#include "cacc/jobs/train_options.hpp"

#include "cacc/data/split.hpp"
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/thesis_images.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/realtime/recipe.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cacc::jobs {

/// Says what is being decoded when it starts (on standard output), and how far it got on a
/// terminal (standard error).
inline data::Progress decoding(const std::string& what) {
  return [what, tty = ::isatty(2) != 0](std::size_t done, std::size_t total) {
    if (done == 1) std::printf("loading %s\n", what.c_str()), std::fflush(stdout);
    if (tty) std::fprintf(stderr, "\r  %zu/%zu images%s", done, total, done == total ? "\n" : "");
  };
}

/// One split (Train, Test or Predict) of a dataset in memory: a thesis-format directory (`format`
/// "thesis") gives what a network of input `input` takes: each image preprocessed with `pp`, or
/// for a profile network (input 1 x 129 x C) each image's spectrum profile, decoded through
/// `cache`; an HDF5 tensor file ("h5") its samples of that split. The recipe records how the
/// samples were made. Errors name `dataset`.
inline TrainData load_split(const std::string& dataset, const std::string& format,
                            const std::string& split, const dsp::PreprocessParams& pp,
                            DynShape input, const data::InputCache& cache) {
  TrainData d;
  d.source = dataset;
  if (format == "thesis") {
    const auto ds = data::read_thesis_dataset(dataset, split, split == "Train");
    for (const auto& s : ds.samples) d.y.push_back(std::uint8_t(s.class_id));
    for (const auto& s : ds.samples) d.joint.push_back(s.window.joint);
    for (int g : data::run_ids(ds)) d.group.push_back(g);
    d.recipe.classes = ds.class_names;
    if (input.h == 1) {
      const auto p = dsp::profile_params_of("profile");
      if (input != DynShape{1, dsp::profile_bins, p->channels()})
        throw Error(dataset + ": thesis images give profiles of 1x129x" +
                    std::to_string(p->channels()) + ", the network takes " + input.str());
      d.x = data::load_profiles(ds, *p, cache,
                                decoding("the spectrum profiles of " +
                                         std::to_string(ds.samples.size()) + " images of " +
                                         dataset));
      d.shape = input, d.recipe.representation = "profile";
    } else {
      d.x = data::load_tensors(
          ds, pp, cache, decoding(std::to_string(ds.samples.size()) + " images of " + dataset));
      d.shape = DynShape{pp.size, pp.size, 3};
      d.recipe.preprocess = pp;
    }
  } else {
    const auto t = data::read_tensor_dataset(dataset);
    const std::uint8_t which = split == "Train" ? 0 : split == "Test" ? 1 : 2;
    auto part = t.select(which); // training reads Train only: Test and Predict stay unseen
    d.x = std::move(part.x), d.y = std::move(part.y), d.group = std::move(part.group);
    d.joint.assign(part.joint.begin(), part.joint.end());
    d.shape = t.shape;
    // The dataset records the recipe's attributes as a model does.
    std::map<std::string, std::string> attrs = {
        {"representation", t.representation},
        {"preprocess", t.preprocess},
        {"window_lead", std::to_string(t.window_lead)},
        {"sample_rate_hz", data::number_str(t.sample_rate_hz)}};
    if (!t.arm_joint_ids.empty()) attrs["joint_ids"] = joint_ids_str(t.arm_joint_ids);
    d.recipe = recipe_of(attrs, t.class_names, dataset);
  }
  return d;
}

/// DIR/predictions.csv (index;class_id;label;p0..;true_class_id) and DIR/summary.txt of the
/// probabilities `p` (n x classes) the model `m` gave the samples of `d`; says where on stdout.
inline void write_predictions(const std::string& dir, const io::Model& m, const TrainData& d,
                              const std::vector<float>& p) {
  const std::size_t n = d.y.size(), k = n ? p.size() / n : 0;
  std::filesystem::create_directories(dir);
  std::vector<std::size_t> count(k, 0);
  std::size_t ok = 0;
  io::write_text_atomically(dir + "/predictions.csv", [&](std::ostream& os) {
    os << "index;class_id;label";
    for (std::size_t c = 0; c < k; ++c) os << ";p" << c;
    os << ";true_class_id\n";
    for (std::size_t i = 0; i < n; ++i) {
      const float* q = p.data() + i * k;
      const std::size_t c = std::size_t(std::max_element(q, q + k) - q);
      ++count[c], ok += c == d.y[i];
      os << i << ";" << c << ";" << (c < m.info.classes.size() ? m.info.classes[c] : "?");
      for (std::size_t j = 0; j < k; ++j) os << ";" << q[j];
      os << ";" << int(d.y[i]) << "\n";
    }
  });
  io::write_text_atomically(dir + "/summary.txt", [&](std::ostream& os) {
    os << "samples=" << n << "\n";
    for (std::size_t c = 0; c < k; ++c)
      os << (c < m.info.classes.size() ? m.info.classes[c] : "?") << "=" << count[c] << "\n";
    if (n) os << "accuracy=" << double(ok) / double(n) << "\n";
  });
  std::printf("%zu predictions in %s/predictions.csv; accuracy %.4f\n", n, dir.c_str(),
              n ? double(ok) / double(n) : 0.0);
}

} // namespace cacc::jobs
