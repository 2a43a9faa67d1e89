// The library's unit: flexarm_link_closed_loop.
#include "link_units.hpp"

namespace flexarm::fmu {
std::unique_ptr<Unit> make_unit() { return std::make_unique<LinkClosedLoopUnit>(); }
}  // namespace flexarm::fmu
