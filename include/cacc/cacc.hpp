#pragma once
/// \file
/// Everything: the core engine and the file formats.
#include "cacc/inference.hpp"
#include "cacc/io.hpp"
