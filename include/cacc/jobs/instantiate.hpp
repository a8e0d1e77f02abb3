#pragma once
/// \file
/// Instantiating a catalogue network's training (train_nets.hpp): `CACC_JOBS_TRAIN_NETWORK(I)` in
/// a translation unit of its own per entry I.
#include "cacc/jobs/train_nets.hpp"

namespace cacc::jobs {
/// The primary definition of catalogue_ops (train_nets.hpp).
template <std::size_t I>
NetOps catalogue_ops() {
  return net_ops<typename registry::catalogue::at<I>::Net>();
}
} // namespace cacc::jobs

/// Instantiates catalogue network I's training and inference operations (net_ops).
#define CACC_JOBS_TRAIN_NETWORK(I) template ::cacc::jobs::NetOps cacc::jobs::catalogue_ops<I>();
