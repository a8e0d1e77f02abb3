// Training's GEMMs (Eigen), compiled once for the training programs: their network translation
// units and every cacc-tune candidate define CACC_TRAIN_GEMM_EXTERN (cacc/train/gemm.hpp).
#include "cacc/train/gemm.hpp"

CACC_TRAIN_GEMM_INSTANTIATE(float)
