#pragma once
/// \file
/// Training: trainable layers, the trainer, optimisers.
#include "cacc/train/optimiser.hpp"
#include "cacc/train/trainer.hpp"
