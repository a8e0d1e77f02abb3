#pragma once
/// \file
/// Training: trainable layers, the trainer, optimisers.
#include "cacc/train/fit.hpp"
#include "cacc/train/memory.hpp"
#include "cacc/train/metrics.hpp"
#include "cacc/train/optimiser.hpp"
#include "cacc/train/trainer.hpp"
