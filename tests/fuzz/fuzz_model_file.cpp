// libFuzzer target: a model file (docs/model-format.md) as the apps load it - the header, the
// metadata the pipeline parses, and the weights checked against a compiled topology: the one of
// three small networks (those of the layer fixtures, which are the seeds) that the file names,
// so that mutations reach the groups, attributes and arrays. (The shipped networks' Dropout
// takes its rate as a float template argument, which the Debian clang 14 this target is built
// with does not support yet; the loader's code is the same for every topology.)
#include "cacc/io/model_file.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/realtime/recipe.hpp"
#include "fuzz_common.hpp"

namespace {
using namespace cacc;
using BatchNormNet = Sequential<Input<4, 5, 6>, BatchNorm>;
using Conv1DNet = Sequential<Input<1, 17, 3>, Conv1D<8, 5, Act::relu>>;
using DenseNet = Sequential<Input<3, 3, 5>, Flatten, Dense<4>>;
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Topology topologies[] = {BatchNormNet::topology(), Conv1DNet::topology(),
                                        DenseNet::topology()};
  const std::string path = cacc::fuzz::hdf5_input(data, size, "model.h5", CACC_FUZZ_TEMPLATES);
  if (path.empty()) return 0;
  return cacc::fuzz::refuse_or_read([&] {
    const io::Model m = io::load_model_for(path, [](const io::ModelInfo& info) -> const Topology& {
      for (const auto& c : topologies)
        if (c.str() == info.topology) return c;
      return topologies[0];
    });
    (void)recipe_of(m.info.metadata, m.info.classes, path);
  });
}
