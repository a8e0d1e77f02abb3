#pragma once
/// \file
/// Images (OpenCV): PNG in/out, preprocessing to network inputs.
#include "cacc/image/augment.hpp"
#include "cacc/image/dataset.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/plot.hpp"
#include "cacc/image/preprocess.hpp"
