#pragma once
/// \file
/// Every layer of the core engine, and Sequential to put them in.
#include "cacc/core/sequential.hpp"
#include "cacc/layers/batchnorm.hpp"
#include "cacc/layers/conv2d.hpp"
#include "cacc/layers/dense.hpp"
#include "cacc/layers/dropout.hpp"
#include "cacc/layers/flatten.hpp"
#include "cacc/layers/global_pool.hpp"
#include "cacc/layers/maxpool2d.hpp"
#include "cacc/layers/relu.hpp"
#include "cacc/layers/softmax.hpp"
