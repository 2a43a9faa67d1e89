// The one compiled copy of the core's heavy parts for programs built with FLEXARM_COMPILED_CORE
// (the CMake target flexarm_compiled): flexarm::simulate with every loop, and the decompositions of
// core/linalg.hpp. Programs of several translation units (the test suite) then compile them once.
#define FLEXARM_COMPILING_CORE 1
#define FLEXARM_COMPILING_LINK_LOOP 1
#include "flexarm/flexarm.hpp"

namespace flexarm {

Result simulate(const Scenario& sc) { return detail::simulate_scenario(sc); }

}  // namespace flexarm
