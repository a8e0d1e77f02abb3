#pragma once
/// \file
/// Datasets: the thesis format, leak-free splits, hard examples.
#include "cacc/data/cross_validation.hpp"
#include "cacc/data/hard_examples.hpp"
#include "cacc/data/log_dataset.hpp"
#include "cacc/data/split.hpp"
#include "cacc/data/tensor_dataset.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/thesis_images.hpp"
#include "cacc/data/windows.hpp"
#include "cacc/realtime/recipe.hpp"
