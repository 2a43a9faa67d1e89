// flexarm: modelling, simulation and adaptive control of robots with elastic joints.
// Header-only C++17 core (Eigen); see spec/SEMANTICS.md and docs/core.md.
//   core/     parameters, the description table, validation
//   plant/    the one-joint elastic-joint plant, disturbances
//   control/  projection, the two-loop adaptive controller
//   sensing/  encoders, noise, filtered velocities       actuator/  saturation
//   sim/      signals, recorder, stop rules, RK4, the closed loop, simulate
//   io/       trace CSV
#pragma once

#include "actuator/saturation.hpp"
#include "control/projection.hpp"
#include "control/two_loop_adaptive.hpp"
#include "core/describe.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"
#include "core/parameters.hpp"
#include "core/validate.hpp"
#include "io/csv.hpp"
#include "plant/disturbance.hpp"
#include "plant/flexible_joint_1.hpp"
#include "reference.hpp"
#include "sensing/sensor.hpp"
#include "sim/closed_loop.hpp"
#include "sim/recorder.hpp"
#include "sim/rk4.hpp"
#include "sim/signals.hpp"
#include "sim/simulate.hpp"
#include "sim/stability.hpp"
#include "sim/stop_rules.hpp"

#define FLEXARM_VERSION_MAJOR 0
#define FLEXARM_VERSION_MINOR 2
#define FLEXARM_VERSION_PATCH 0

namespace flexarm {

/// Calls `visit(name, value)` for every figure of the one-joint profile's summary.json
/// (spec/SEMANTICS.md "Outputs"), in order: a std::string (status, reason), long long or double.
template <typename Visitor>
void visit_summary_fields(const Summary& s, Visitor&& visit) {
    visit("status", s.status);
    visit("reason", s.reason);
    visit("stop_time", s.stop_time);
    visit("steps", s.steps);
    visit("rms_error", s.rms_error);
    visit("max_abs_error", s.max_abs_error);
    visit("J_hat_final", s.J_hat_final);
    visit("b_hat_final", s.b_hat_final);
    visit("q_final", s.q_final);
    visit("q_dot_final", s.q_dot_final);
    visit("theta_final", s.theta_final);
    visit("theta_dot_final", s.theta_dot_final);
}

/// The core-v2 figures that follow them in summary.json of the C++ and Python tools.
template <typename Visitor>
void visit_summary_extras(const Summary& s, Visitor&& visit) {
    visit("peak_deflection", s.peak_deflection);
    visit("peak_elastic_torque", s.peak_elastic_torque);
    visit("saturation_fraction", s.saturation_fraction);
    if (s.link) {
        visit("first_mode_frequency", s.link->first_frequency);
        visit("composite_index", s.link->composite_index);
        visit("cost_error", s.link->cost_error);
        visit("cost_modal", s.link->cost_modal);
        visit("cost_modal_rate", s.link->cost_modal_rate);
        visit("cost_effort", s.link->cost_effort);
        visit("peak_tip_deflection", s.link->peak_tip_deflection);
        visit("omitted_energy_peak", s.link->omitted_energy_peak);
        visit("omitted_energy_mean", s.link->omitted_energy_mean);
        if (s.link->payload) {
            visit("tip_mass_hat_final", s.link->tip_mass_hat_final);
            visit("tip_mass_error", s.link->tip_mass_error);
        }
    }
    if (s.arm_first_frequency) visit("first_mode_frequency", *s.arm_first_frequency);
    if (s.integration) {  // sim.integrator = dopri5
        visit("accepted_steps", s.integration->accepted);
        visit("rejected_steps", s.integration->rejected);
        visit("min_step", s.integration->min_step);
        visit("max_step", s.integration->max_step);
        visit("median_step", s.integration->median_step);
        visit("derivative_evaluations", s.integration->evaluations);
    }
}

}  // namespace flexarm
