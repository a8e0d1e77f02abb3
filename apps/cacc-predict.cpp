// cacc-predict: classify preprocessed network inputs with a model file.
//   cacc-predict --model M.h5 --raw --input X.h5 --csv OUT.csv
#include "cacc/io/atomic.hpp"
#include "cacc/io/tensor_file.hpp"
#include "common/registry.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace {

std::string shortest(float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

int run(const std::string& model_path, const std::string& input, const std::string& dataset,
        const std::string& csv) {
  auto loaded = cacc::apps::load_network(model_path);
  auto& net = *loaded.net;
  const auto batch = cacc::io::read_tensor_batch(input, dataset, net.input_shape());
  const std::size_t k = net.output_size();
  std::vector<float> probs(batch.n * k);
  net.forward_batch(batch.data, probs);

  std::vector<std::size_t> counts(k, 0);
  cacc::io::write_text_atomically(csv, [&](std::ostream& os) {
    os << "index;class_id;label";
    for (std::size_t c = 0; c < k; ++c) os << ";p" << c;
    os << "\n";
    for (std::size_t i = 0; i < batch.n; ++i) {
      const float* p = probs.data() + i * k;
      const std::size_t best = std::size_t(std::max_element(p, p + k) - p);
      ++counts[best];
      os << i << ";" << best << ";" << loaded.info.classes[best];
      for (std::size_t c = 0; c < k; ++c) os << ";" << shortest(p[c]);
      os << "\n";
    }
  });
  std::cout << "model: " << model_path << " (" << loaded.name << ")\n";
  for (std::size_t c = 0; c < k; ++c)
    std::cout << loaded.info.classes[c] << ": " << counts[c] << "\n";
  std::cout << "wrote " << batch.n << " predictions to " << csv << "\n";
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"cacc-predict: classify contact states with a cacc model file"};
  std::string model, input, csv, dataset = "/x";
  bool raw = false;
  app.add_option("--model", model, "model file (HDF5, docs/model-format.md)")->required();
  app.add_option("--input", input, "input file")->required();
  app.add_flag("--raw", raw, "input is an HDF5 tensor batch, already preprocessed ([N, H, W, C])");
  app.add_option("--raw-dataset", dataset, "dataset inside the --raw input file")
      ->capture_default_str();
  app.add_option("--csv", csv, "output CSV: index;class_id;label;p0;p1;...")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (!raw)
      throw cacc::Error("only --raw input (an HDF5 tensor batch) is supported so far; images and "
                        "robot logs come with the data pipeline");
    return run(model, input, dataset, csv);
  } catch (const std::exception& e) {
    std::cerr << "cacc-predict: error: " << e.what() << "\n";
    return 1;
  }
}
