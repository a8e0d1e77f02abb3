#pragma once
/// \file
/// The core room: shapes, tensors, Sequential, Network, AnyNetwork, Weights, Topology. The layers
/// and the named models are cacc/inference.hpp's.
#include "cacc/core/any_network.hpp"
#include "cacc/core/network.hpp"
#include "cacc/core/tensor.hpp"
