// The one compiled copy, in flexarm._core, of flexarm::simulate (the one joint's loops and its
// controllers): _core is built with FLEXARM_COMPILED_CORE (python/CMakeLists.txt), so its other
// translation units compile only their own code and all of them compile side by side. The flexible
// link's loop: core_link_loop.cpp; Eigen's decompositions (core/linalg.hpp): core_linalg.cpp.
#include "flexarm/flexarm.hpp"

namespace flexarm {

Result simulate(const Scenario& sc) { return detail::simulate_scenario(sc); }

}  // namespace flexarm
