// The one compiled copy, in flexarm._core, of the core's dense decompositions (core/linalg.hpp:
// Eigen's eigen-, LU and SV decompositions), beside core_simulate.cpp, which only declares them.
#define FLEXARM_COMPILING_CORE 1
#include "flexarm/core/linalg.hpp"
