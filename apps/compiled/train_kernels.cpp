// Training's GEMMs and layer bodies, compiled once for the training programs: their network
// translation units and every cacc-tune candidate define CACC_TRAIN_EXTERN
// (cacc/train/instantiate.hpp).
#include "cacc/train/instantiate.hpp"

CACC_TRAIN_INSTANTIATE(float)
