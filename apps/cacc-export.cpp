// cacc-export: a model file as one C++ header, for control-loop builds with no file I/O and no
// HDF5: the network type, the weights as constexpr arrays (BatchNorm folded into a per-channel
// scale and shift), the representation and preprocessing the model was trained with.
//   cacc-export --model M.h5 --out model.hpp [--namespace my_model]
#include "cacc/codegen/model_header.hpp"
#include "cacc/data/model_metadata.hpp"
#include "common/flags.hpp"
#include "common/registry.hpp"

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
    const apps::NetworkEntry& entry = apps::network_of(model);
    const io::Model m = io::load_model(model, entry.topology);
    data::check_model_metadata(m.info.metadata, model);
    codegen::write_model_header(model, m, entry.topology, entry.type, entry.name, ns, out);
    const std::string rep = dsp::representation_of(m.info.metadata);
    std::cout << "wrote " << out << " (" << entry.name << ", " << rep << ")\n";
  } catch (const std::exception& e) {
    std::cerr << "cacc-export: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
