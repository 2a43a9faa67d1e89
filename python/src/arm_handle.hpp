// How _pinocchio hands the core the n-joint arm. _core is compiled without Pinocchio (so that the
// arm, a build of minutes, can be added later without compiling the core again); _pinocchio, when
// it is imported, passes a capsule named kArmCapsule holding an ArmHandle to _core._set_arm, and
// the core's simulate() then runs plant.kind = "flexible_joint" through it (flexarm::arm_simulator),
// and its SampledRun the arm under a controller of one's own (external_run).
// Both modules are compiled from the same headers by the same build; the sizes guard against a
// _pinocchio left over from another build.
#pragma once

#include <cstddef>
#include <memory>

#include "flexarm/core/parameters.hpp"
#include "flexarm/sim/simulate.hpp"

namespace flexarm_python {

/// The capsule's name carries a layout number, raised when a type the handle passes changes its
/// layout but not its size (2: a trace's columns are views of one block, flexarm::Column).
inline constexpr const char* kArmCapsule = "flexarm.ArmHandle/2";

struct ArmHandle {
    std::size_t handle_size;  ///< sizeof(ArmHandle): a _pinocchio of another layout is refused
    std::size_t scenario_size;
    std::size_t result_size;
    flexarm::Result (*simulate)(const flexarm::Scenario&);
    /// The arm's sampled loop under a law of the caller's (flexarm.simulate(..., controller=law)).
    std::unique_ptr<flexarm::ExternalRun> (*external_run)(const flexarm::Scenario&);
};

}  // namespace flexarm_python
