#pragma once
/// \file
/// Compiling training's kernels once per program. The GEMMs (gemm.hpp) and the bodies of the
/// trainable layers (layers/: ConvTrain, DenseTrain, BatchNorm, MaxPoolTrain, GlobalPoolTrain,
/// DropoutTrain) depend on the element type only, not on a network's shapes, yet every
/// translation unit that trains a network would compile them again (a cacc-tune candidate spends
/// most of its compile there). A translation unit compiled with CACC_TRAIN_EXTERN defined sees
/// the GEMMs as declarations (and no Eigen) and the layers' float instantiations as explicit
/// instantiation declarations; exactly one translation unit of the program includes this header
/// without it and writes CACC_TRAIN_INSTANTIATE(float) (apps/common/train_kernels.cpp does).
/// Without CACC_TRAIN_EXTERN nothing changes: cacc stays header-only.
#include "cacc/train/gemm.hpp"
#include "cacc/train/layers/batchnorm.hpp"
#include "cacc/train/layers/conv2d.hpp"
#include "cacc/train/layers/dense.hpp"
#include "cacc/train/layers/simple.hpp"

#define CACC_TRAIN_INSTANTIATE(T)                                                                  \
  CACC_TRAIN_GEMM_INSTANTIATE(T)                                                                   \
  template struct cacc::train::ConvTrain<T>;                                                       \
  template struct cacc::train::DenseTrain<T>;                                                      \
  template struct cacc::train::Trainable<cacc::BatchNorm, T>;                                      \
  template struct cacc::train::MaxPoolTrain<T>;                                                    \
  template struct cacc::train::GlobalPoolTrain<T>;                                                 \
  template struct cacc::train::DropoutTrain<T>;
