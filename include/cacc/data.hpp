#pragma once
/// \file
/// Datasets: the thesis format, leak-free splits.
#include "cacc/data/split.hpp"
#include "cacc/data/thesis_dataset.hpp"
#include "cacc/data/windows.hpp"
