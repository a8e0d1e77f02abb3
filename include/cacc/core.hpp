#pragma once
/// \file
/// What a control loop needs: layers, Sequential, Network, the thesis models. No HDF5, no OpenCV.
#include "cacc/core/any_network.hpp"
#include "cacc/core/network.hpp"
#include "cacc/core/tensor.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
