#pragma once
/// \file
/// What a control loop's inference needs (the cacc::core target): core, every layer, the named
/// models. No HDF5, no OpenCV. (cacc/core.hpp is the core room alone.)
#include "cacc/core.hpp"
#include "cacc/layers/layers.hpp"
#include "cacc/models/profile.hpp"
#include "cacc/models/thesis.hpp"
