// The one compiled copy, in flexarm._core, of the flexible link's closed loop
// (flexarm::simulate_flexible_link, sim/flexible_link_loop.hpp), beside core_simulate.cpp.
#define FLEXARM_COMPILING_LINK_LOOP 1
#include "flexarm/flexarm.hpp"
