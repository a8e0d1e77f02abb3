#pragma once
// The networks cacc-train trains: the catalogue's (catalogue.hpp). Each is instantiated once, in
// the translation unit CMake generates for it (catalogue_train_I.cpp, so that the two cores
// compile them in parallel); a program that names them here (cacc-train.cpp) only declares them.
#include "catalogue.hpp"
#include "train_main.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace cacc::apps {

/// net_ops of catalogue network I: declared here, instantiated in catalogue_train_I.cpp.
template <std::size_t I>
NetOps catalogue_ops();

/// Every catalogue network as cacc-train offers it (--net NAME).
inline std::vector<TrainNet> catalogue_train_nets() {
  std::vector<TrainNet> v;
  catalogue::for_each_index([&]<std::size_t I>() {
    using E = catalogue::at<I>;
    v.push_back({std::string(E::flag), std::string(E::type), &catalogue_ops<I>});
  });
  return v;
}

} // namespace cacc::apps
