#pragma once
/// \file
/// Images (OpenCV): PNG in/out, preprocessing to network inputs, augmentation, the spectrum
/// profile an image shows.
#include "cacc/image/augment.hpp"
#include "cacc/image/io.hpp"
#include "cacc/image/preprocess.hpp"
#include "cacc/image/profile.hpp"
