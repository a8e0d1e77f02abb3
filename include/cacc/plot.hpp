#pragma once
/// \file
/// Pictures people would rather see than read: a log's joints with its labels, a prediction
/// timeline, training curves (OpenCV drawing of io and train objects).
#include "cacc/plot/history.hpp"
#include "cacc/plot/log.hpp"
