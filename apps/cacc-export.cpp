// cacc-export: a model file as one C++ header, for control-loop builds with no file I/O and no
// HDF5: the network type, the weights as constexpr arrays (BatchNorm folded into a per-channel
// scale and shift), the representation and preprocessing the model was trained with.
//   cacc-export --model M.h5 --out model.hpp [--namespace my_model]
#include "cacc/codegen/model_header.hpp"
#include "cacc/io/atomic.hpp"
#include "cacc/registry/networks.hpp"
#include "common/flags.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

using namespace cacc;

int main(int argc, char** argv) {
  CLI::App app{"cacc-export: write a model file as a C++ header (network type, constexpr "
               "weights with BatchNorm folded, preprocessing) for builds without file I/O"};
  std::string model, out, ns = "cacc_model";
  app.add_option("--model", model, "model file (HDF5)")->required();
  app.add_option("--out", out, "header to write")->required();
  app.add_option("--namespace", ns, "C++ namespace of the generated names")->capture_default_str();
  app.footer("Example:\n  cacc-export --model M.h5 --out model.hpp --namespace my_model");
  cacc::apps::standard_flags(app, argv[0]);
  CLI11_PARSE(app, argc, argv);
  try {
    codegen::check_namespace(ns); // before the model is read
    io::check_writable(out);
    io::check_not_input(out, "--out", {model});
    const registry::OpenedModel o = registry::open_model(model);
    const registry::NetworkEntry& entry = *o.entry;
    codegen::write_model_header(model, o.model, o.recipe, entry.topology, entry.type, entry.name,
                                ns, out);
    std::cout << "wrote " << out << " (" << entry.name << ", " << o.recipe.representation << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "cacc-export: error: " << cacc::cli::what(e) << "\n";
    return 1;
  }
  return 0;
}
