// cacc-ensemble: trained models of one network joined into one ensemble file (docs/model-format.md,
// `/members`), whose class probabilities are its members' mean in every program that runs it, as
// `cacc-train --ensemble` writes when it trains the members together. The networks must be the
// same compiled network with the same inputs (representation, preprocessing, window); members of
// an ensemble given are all kept. The result carries no operating point: calibrate it
// (cacc-calibrate), since the mean's probabilities are not any member's.
//   cacc-ensemble --models a.h5 b.h5 [c.h5 ...] --out e.h5
#include "cacc/io/atomic.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/registry/networks.hpp"
#include "common/flags.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <vector>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-ensemble: join trained models of one network into one ensemble model whose "
               "class probabilities are their mean"};
  std::vector<std::string> models;
  std::string out;
  app.add_option("--models,--model", models, "the models to join (HDF5), 2 or more")->required();
  app.add_option("--out", out, "the ensemble model")->required();
  app.footer("Example:\n  cacc-ensemble --models seed1.h5 seed2.h5 seed3.h5 --out ens.h5\n"
             "  cacc-calibrate --model ens.h5 --logs val-*.h5 --out ens-calibrated.h5");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    if (models.size() < 2)
      throw Error("--models: give 2 or more models to join (one is already a model)");
    io::check_writable(out);
    io::check_not_input(out, "--out", models);
    std::vector<registry::OpenedModel> opened;
    std::vector<Weights> members;
    for (const auto& path : models) {
      opened.push_back(registry::open_model(path)); // names the file on a mismatch
      const registry::OpenedModel& o = opened.back();
      if (o.entry != opened.front().entry)
        throw Error(path + ": another network than " + models.front() + "'s (" +
                    opened.front().entry->name + "): an ensemble's members are one network");
      check_same_inputs(opened.front().recipe, models.front(), o.recipe, path);
      for (auto& w : o.model.all()) members.push_back(std::move(w));
    }
    const registry::NetworkEntry& net = *opened.front().entry;
    if (int(members.size()) > io::max_ensemble)
      throw Error("--models: " + std::to_string(members.size()) + " networks in all; an ensemble " +
                  "holds at most " + std::to_string(io::max_ensemble));
    // The first model's recipe without its operating point, and its metadata less what no longer
    // describes the result.
    ModelRecipe recipe = opened.front().recipe;
    recipe.operating_point.reset();
    auto md = with_recipe(opened.front().model.info.metadata, recipe);
    for (const char* k : {"seed", "val_accuracy", "best_epoch", "epochs_run"}) md.erase(k);
    std::string from;
    for (const auto& p : models) from += (from.empty() ? "" : ";") + p;
    md["joined_from"] = from;
    io::save_model(out, net.topology, members, recipe.classes, md);
    std::printf("members=%zu network=%s\n", members.size(), net.name.c_str());
    std::printf("wrote %s (no operating point: cacc-calibrate it)\n", out.c_str());
  } catch (const std::exception& e) {
    std::cerr << "cacc-ensemble: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
