#pragma once
/// \file
/// cacc's version (cacc::version, "MAJOR.MINOR.PATCH").
#include "cacc/core/version.hpp"
