#pragma once
/// \file
/// File formats (HDF5): model files, tensor batches.
#include "cacc/io/log_file.hpp"
#include "cacc/io/model_file.hpp"
#include "cacc/io/tensor_file.hpp"
