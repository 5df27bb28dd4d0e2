#pragma once
/// \file material/piecewise_linear.hpp
/// PiecewiseLinear moved to core/piecewise_linear.hpp (a parameter type, not a material); this
/// header stays for code that includes it by its old name.
#include "femdem/core/piecewise_linear.hpp"
