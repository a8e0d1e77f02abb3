#pragma once
/// \file
/// Signal processing (FFTW): matplotlib-exact PSD, the thesis image, window -> network tensor.
#include "cacc/dsp/psd.hpp"
#include "cacc/dsp/representation.hpp"
#include "cacc/dsp/thesis_image.hpp"
#include "cacc/dsp/thesis_tensor.hpp"
