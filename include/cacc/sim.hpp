#pragma once
/// \file
/// The robot-log simulator (orocos-kdl).
#include "cacc/sim/simulator.hpp"
