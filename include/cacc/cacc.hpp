#pragma once
/// \file
/// Everything: the core engine and the file formats.
#include "cacc/core.hpp"
#include "cacc/io.hpp"
