#pragma once
/// \file
/// The networks cacc-train trains: the catalogue's (registry/catalogue.hpp). Each is
/// instantiated once, in a translation unit of its own: there include jobs/instantiate.hpp and
/// write `CACC_JOBS_TRAIN_NETWORK(I)` for catalogue entry I (cacc's apps have CMake generate one
/// per entry, so the two cores compile them in parallel); a program that lists them
/// (catalogue_train_nets) only declares them.
#include "cacc/jobs/net_ops.hpp"
#include "cacc/registry/catalogue.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace cacc::jobs {

/// net_ops of catalogue network I: declared here, defined and instantiated by
/// CACC_JOBS_TRAIN_NETWORK(I) (jobs/instantiate.hpp).
template <std::size_t I>
NetOps catalogue_ops();

/// Every catalogue network as cacc-train offers it (--net NAME); a translation unit that calls
/// this instantiates no network.
inline std::vector<TrainNet> catalogue_train_nets() {
  std::vector<TrainNet> v;
  registry::catalogue::for_each_index([&]<std::size_t I>() {
    using E = registry::catalogue::at<I>;
    v.push_back({std::string(E::flag), std::string(E::type), &catalogue_ops<I>});
  });
  return v;
}

} // namespace cacc::jobs
