// The description table of every scenario key: section, key, kind, unit, rule, profile and
// description, bound to the field of Scenario that holds it. It is the one place a key is written:
// validation (core/validate.hpp), the readers of the command line and of the Python package, the
// Python dataclasses, the generated spec/schema/scenario.schema.json and the docs all come from it.
#pragma once

#include <cstddef>
#include <iterator>
#include <string>
#include <type_traits>
#include <vector>

#include "../control/registry.hpp"
#include "field.hpp"
#include "parameters.hpp"

namespace flexarm {

/// A [min, max] pair bound to two fields.
template <typename D>
struct Bounds {
    D& min;
    D& max;
};

/// One row per section: its name, description and profile.
struct SectionInfo {
    const char* name;
    const char* doc;
    bool core;
};

inline constexpr SectionInfo kSections[] = {
    {"plant", "", false},
    {"controller", "", false},
    {"adaptation", "", false},
    {"initial", "", false},
    {"reference", "q_d(t) = offset + sum_i amplitudes[i] sin(frequencies[i] t + phases[i]).", false},
    {"actuator", "", true},
    {"disturbance", "d(t) = constant + step H(t - step_time) + sine_amplitude sin(sine_frequency t), on each side.", true},
    {"sensing", "", true},
    {"sim", "", false},
    {"limits", "", false},
    {"arm", "The n-joint elastic-joint arm of plant.kind = flexible_joint (docs/arm.md): links from a URDF, the elastic-joint data per joint. Lists have one entry per joint unless said otherwise; an empty list takes the default.", true},
    {"link", "What the flexible link's controller assumes and how its runs are scored (plant.kind = flexible_link; docs/flexible_link.md): J_c = int (Q_q e^2 + eta^T Q_eta eta + eta_dot^T Q_d eta_dot + R u^2) dt with Q_q = cost_error, Q_eta = cost_modal diag(omega_i^2), Q_d = cost_modal_rate I, R = cost_effort.", true},
};

/// The cross-field rules (the schema's x-rules); validate() enforces each.
inline constexpr const char* kCrossFieldRules[] = {
    "Every number is finite (no NaN, no infinity).",
    "adaptation.J_bounds: 0 < min <= max.  adaptation.b_bounds: 0 <= min <= max.",
    "initial.J_hat lies in adaptation.J_bounds; initial.b_hat lies in adaptation.b_bounds.",
    "reference.frequencies has as many entries as reference.amplitudes; reference.phases is empty or has as many entries too.",
    "sim.t_final / sim.dt is an integer N, within a relative 1e-9: |N dt - t_final| <= 1e-9 t_final, N = round(t_final/dt); 1 <= N <= 50,000,000.",
    "sim.dt resolves the elastic mode: dt <= 2 pi / (20 omega_e), omega_e = sqrt(K (1/J_m + 1/J_l)), i.e. at least 20 steps per elastic period.",
    "limits.max_deflection, when positive, is not already exceeded by initial.state.",
    "controller.stiffness, controller.motor_inertia, controller.motor_damping: the string \"plant\" or a number (> 0, > 0, >= 0).",
    "controller.sample_period is 0 or a whole multiple of sim.dt (within a relative 1e-9) and at most sim.t_final.",
    "controller.delay_samples > 0, sensing.link_noise > 0, sensing.motor_noise > 0 and sensing.velocity = filtered_difference need controller.sample_period > 0.",
    "Integer keys (type integer) take whole numbers only, at most 2^53.",
    "plant.kind = flexible_joint: arm.urdf names a URDF of 1-DOF joints (after arm.locked_joints); arm.stiffness and arm.motor_inertia have one entry per joint or come from each joint's URDF <transmission> (docs/arm.md), the other per-joint lists none or one; arm.initial_estimates, estimate_min and estimate_max none or 11 per joint, min <= initial <= max; sim.dt <= 2 pi / (20 omega_max) with omega_j = sqrt(K_j (1/J_m,j + 1/M_jj(q0))); checked when the run starts (needs Pinocchio).",
};

/// kCrossFieldRules, then each controller kind's rules (control/registry.hpp): the schema's x-rules.
inline std::vector<std::string> cross_field_rules() {
    std::vector<std::string> out(std::begin(kCrossFieldRules), std::end(kCrossFieldRules));
    for (const auto& kind : controller_kinds()) out.insert(out.end(), kind.rules.begin(), kind.rules.end());
    return out;
}

/// Calls `v(field, value)` for every key of the scenario, in schema order. `value` is a double&,
/// long long&, std::string&, std::optional<double>&, Bounds<double>, std::vector<double>& or
/// std::array<double, 4>& (const when `sc` is), as Field::kind says.
template <typename S, typename Visitor>
void describe(S& sc, Visitor&& v) {
    static_assert(std::is_same_v<std::remove_const_t<S>, Scenario>, "describe takes a Scenario");
    using D = std::conditional_t<std::is_const_v<S>, const double, double>;
    v(Field{"", "name", Kind::text, Rule::any, "", false, "", "Scenario name; used for the default output folder."}, sc.name);
    v(Field{"", "description", Kind::text, Rule::any, "", false, "", "Free text."}, sc.description);
    v(Field{"plant", "kind", Kind::choice, Rule::any, "", true, "flexible_joint_1|flexible_link|flexible_joint",
            "Plant model: flexible_joint_1 is the one-joint rigid-link elastic-joint plant of lesson section 4; flexible_link is a slender Euler-Bernoulli link on a hub (sections 3 and 8; plant.beam_* to plant.modal_damping); flexible_joint is the n-joint arm of [arm] (needs Pinocchio)."}, sc.plant.kind);
    v(Field{"plant", "link_inertia", Kind::number, Rule::positive, "kg·m²", false, "",
            "J_l, true link inertia (unknown to the controller)."}, sc.plant.link_inertia);
    v(Field{"plant", "link_damping", Kind::number, Rule::nonnegative, "N·m·s/rad", false, "",
            "b_l, true link viscous damping (unknown to the controller)."}, sc.plant.link_damping);
    v(Field{"plant", "motor_inertia", Kind::number, Rule::positive, "kg·m²", false, "",
            "J_m, motor (rotor) inertia."}, sc.plant.motor_inertia);
    v(Field{"plant", "motor_damping", Kind::number, Rule::nonnegative, "N·m·s/rad", false, "",
            "b_m, motor viscous damping."}, sc.plant.motor_damping);
    v(Field{"plant", "stiffness", Kind::number, Rule::positive, "N·m/rad", false, "",
            "K, joint stiffness (known to the controller)."}, sc.plant.stiffness);
    v(Field{"plant", "joint_damping", Kind::number, Rule::nonnegative, "N·m·s/rad", true, "",
            "D, transmission damping: tau_s = K (theta - q) + D (theta_dot - q_dot)."}, sc.plant.joint_damping);
    v(Field{"plant", "link_coulomb", Kind::number, Rule::nonnegative, "N·m", true, "",
            "Smooth Coulomb friction on the link, F tanh(q_dot / v_c); unmodelled by the controller."}, sc.plant.link_coulomb);
    v(Field{"plant", "motor_coulomb", Kind::number, Rule::nonnegative, "N·m", true, "",
            "Smooth Coulomb friction on the motor, F tanh(theta_dot / v_c); unmodelled by the controller."}, sc.plant.motor_coulomb);
    v(Field{"plant", "coulomb_velocity", Kind::number, Rule::positive, "rad/s", true, "",
            "v_c, velocity scale of the tanh that smooths the Coulomb friction."}, sc.plant.coulomb_velocity);
    v(Field{"plant", "beam_length", Kind::number, Rule::positive, "m", true, "",
            "flexible_link: L, length of the link from the hub axis to the tip."}, sc.plant.beam_length);
    v(Field{"plant", "beam_mass", Kind::number, Rule::positive, "kg", true, "",
            "flexible_link: rho A L, mass of the uniform link."}, sc.plant.beam_mass);
    v(Field{"plant", "beam_EI", Kind::number, Rule::positive, "N·m²", true, "",
            "flexible_link: EI, flexural rigidity in the plane of motion."}, sc.plant.beam_EI);
    v(Field{"plant", "beam_thickness", Kind::number, Rule::nonnegative, "m", true, "",
            "flexible_link: thickness of the link, for the root strain (thickness / 2) w''(0); 0 records no root_strain column."}, sc.plant.beam_thickness);
    v(Field{"plant", "tip_mass", Kind::number, Rule::nonnegative, "kg", true, "",
            "flexible_link: payload mass at the tip (changes the modes; the adaptive payload estimate's true value)."}, sc.plant.tip_mass);
    v(Field{"plant", "tip_inertia", Kind::number, Rule::nonnegative, "kg·m²", true, "",
            "flexible_link: rotary inertia of the payload about its own centre, at the tip."}, sc.plant.tip_inertia);
    v(Field{"plant", "hub_inertia", Kind::number, Rule::positive, "kg·m²", true, "",
            "flexible_link: inertia of the hub and drive at the output shaft (the link clamped to it)."}, sc.plant.hub_inertia);
    v(Field{"plant", "hub_damping", Kind::number, Rule::nonnegative, "N·m·s/rad", true, "",
            "flexible_link: viscous friction at the hub."}, sc.plant.hub_damping);
    v(Field{"plant", "drive", Kind::choice, Rule::any, "", true, "rigid|elastic",
            "flexible_link: rigid, the drive turns the hub directly (theta = q); elastic, the link behind an elastic joint: the motor (motor_inertia, motor_damping) turns the hub through the joint spring tau_s = K (theta - q) + D (theta' - q') (stiffness, joint_damping), and the controller's motor servo acts on it (joint and link flexibility together)."}, sc.plant.drive);
    v(Field{"plant", "modes", Kind::integer, Rule::nonnegative, "1", true, "",
            "flexible_link: r, clamped assumed modes simulated (1 to 30; 0, a rigid link, with drive = elastic); sim.dt must resolve the highest."}, sc.plant.modes);
    v(Field{"plant", "modal_damping", Kind::number, Rule::nonnegative, "1", true, "",
            "flexible_link: damping ratio zeta of every mode, D_eta = diag(2 zeta omega_i)."}, sc.plant.modal_damping);
    v(Field{"controller", "kind", Kind::choice, Rule::any, "", true, controller_kind_choices(), controller_kind_doc()}, sc.controller.kind);
    v(Field{"controller", "lambda", Kind::number, Rule::positive, "1/s", false, "",
            "Filtered-error bandwidth: s = e_dot + lambda e."}, sc.controller.lambda);
    v(Field{"controller", "k_s", Kind::number, Rule::positive, "N·m·s/rad", false, "",
            "Outer-loop gain on s in the desired elastic torque."}, sc.controller.k_s);
    v(Field{"controller", "k_pm", Kind::number, Rule::positive, "N·m/rad", false, "",
            "Motor servo proportional gain on theta - theta_d."}, sc.controller.k_pm);
    v(Field{"controller", "k_dm", Kind::number, Rule::nonnegative, "N·m·s/rad", false, "",
            "Motor servo derivative gain on theta_dot - q_dot_r."}, sc.controller.k_dm);
    v(Field{"controller", "inner_loop", Kind::choice, Rule::any, "", true, "servo|servo_feedforward|backstepping",
            "Motor-side loop: servo is the lesson's u = tau_s - k_pm (theta - theta_d) - k_dm (theta_dot - q_dot_r); servo_feedforward adds the motor-acceleration feed-forward J_m' q_ddot_r + b_m' q_dot_r of the controller's model; backstepping realises tau_d through the joint with a Lyapunov proof for the whole loop (k_z1, k_z2, adaptation.gamma_rho, gamma_beta; continuous control, no projection)."}, sc.controller.inner_loop);
    v(Field{"controller", "k_z1", Kind::number, Rule::positive, "1/s", true, "",
            "Backstepping: gain on the torque error z1 = tau_s - tau_d."}, sc.controller.k_z1);
    v(Field{"controller", "k_z2", Kind::number, Rule::positive, "1/s", true, "",
            "Backstepping: gain on the torque-rate error z2 = tau_s' - alpha1."}, sc.controller.k_z2);
    v(Field{"controller", "stiffness", Kind::number_or_plant, Rule::positive, "N·m/rad", true, "",
            "The controller's nominal K; \"plant\" uses the plant's true value (the lesson's assumption)."}, sc.controller.stiffness);
    v(Field{"controller", "motor_inertia", Kind::number_or_plant, Rule::positive, "kg·m²", true, "",
            "The controller's nominal J_m (used by servo_feedforward); \"plant\" uses the plant's value."}, sc.controller.motor_inertia);
    v(Field{"controller", "motor_damping", Kind::number_or_plant, Rule::nonnegative, "N·m·s/rad", true, "",
            "The controller's nominal b_m (used by servo_feedforward); \"plant\" uses the plant's value."}, sc.controller.motor_damping);
    v(Field{"controller", "sample_period", Kind::number, Rule::nonnegative, "s", true, "",
            "0: continuous control, evaluated in every RK4 stage. > 0: sampled control at this period (a whole multiple of sim.dt) with zero-order hold; the estimates then advance once per sample."}, sc.controller.sample_period);
    v(Field{"controller", "delay_samples", Kind::integer, Rule::nonnegative, "samples", true, "",
            "Whole samples between a measurement and the command it produces (needs sample_period > 0)."}, sc.controller.delay_samples);
    for (const auto& kind : controller_kinds())  // the keys a controller kind adds (control/registry.hpp)
        for (const auto& row : kind.keys) v(row.field, sc.controller.*row.member);
    v(Field{"adaptation", "gamma_J", Kind::number, Rule::nonnegative, "kg·m²·s²/rad²", false, "",
            "Adaptation gain of J_hat (0 freezes the estimate)."}, sc.adaptation.gamma_J);
    v(Field{"adaptation", "gamma_b", Kind::number, Rule::nonnegative, "N·m·s²/rad³", false, "",
            "Adaptation gain of b_hat (0 freezes the estimate)."}, sc.adaptation.gamma_b);
    v(Field{"adaptation", "J_bounds", Kind::bounds, Rule::positive, "kg·m²", false, "",
            "[min, max] projection interval of J_hat; 0 < min <= max."}, Bounds<D>{sc.adaptation.J_min, sc.adaptation.J_max});
    v(Field{"adaptation", "b_bounds", Kind::bounds, Rule::nonnegative, "N·m·s/rad", false, "",
            "[min, max] projection interval of b_hat; 0 <= min <= max."}, Bounds<D>{sc.adaptation.b_min, sc.adaptation.b_max});
    v(Field{"adaptation", "projection", Kind::choice, Rule::any, "", true, "box",
            "Convex set the estimates are projected onto: box is [J_bounds] x [b_bounds]."}, sc.adaptation.projection);
    v(Field{"adaptation", "leakage", Kind::number, Rule::nonnegative, "1/s", true, "",
            "sigma of the sigma-modification: a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0)); 0 is pure adaptation."}, sc.adaptation.leakage);
    v(Field{"adaptation", "J_nominal", Kind::number, Rule::any, "kg·m²", true, "",
            "a_0 for J_hat: the value leakage pulls toward."}, sc.adaptation.J_nominal);
    v(Field{"adaptation", "b_nominal", Kind::number, Rule::any, "N·m·s/rad", true, "",
            "a_0 for b_hat: the value leakage pulls toward."}, sc.adaptation.b_nominal);
    v(Field{"adaptation", "on_saturation", Kind::choice, Rule::any, "", true, "freeze|continue",
            "What the estimates do while the actuator saturates: freeze (hold them) or continue (adapt as if unsaturated)."}, sc.adaptation.on_saturation);
    v(Field{"adaptation", "stiffness", Kind::choice, Rule::any, "", true, "known|estimate",
            "known: the law uses the controller's K (controller.stiffness). estimate: K_hat from the motor side, K_hat' = gamma_K phi (y_f - K_hat phi) / (1 + phi^2) with phi = H[theta - q], y_f = H[u] - J_m H[theta''] - b_m H[theta'], H = a/(s + a), from the controller's K; used in theta_d and the servo (continuous control, one joint)."}, sc.adaptation.stiffness);
    v(Field{"adaptation", "gamma_K", Kind::number, Rule::nonnegative, "1/(s·rad²)", true, "",
            "Gain of the stiffness estimate (adaptation.stiffness = estimate)."}, sc.adaptation.gamma_K);
    v(Field{"adaptation", "stiffness_filter", Kind::number, Rule::positive, "rad/s", true, "",
            "Corner a of the filter H(s) = a/(s + a) of the stiffness estimate."}, sc.adaptation.stiffness_filter);
    v(Field{"adaptation", "gamma_rho", Kind::number, Rule::nonnegative, "(kg·m²)⁻² per (N·m)²", true, "",
            "Backstepping: gain of rho_hat, the estimate of 1/J_l (from 1/J_hat at t = 0)."}, sc.adaptation.gamma_rho);
    v(Field{"adaptation", "gamma_beta", Kind::number, Rule::nonnegative, "s⁻² per (N·m)²", true, "",
            "Backstepping: gain of beta_hat, the estimate of b_l/J_l (from b_hat/J_hat at t = 0)."}, sc.adaptation.gamma_beta);
    v(Field{"initial", "J_hat", Kind::number, Rule::any, "kg·m²", false, "",
            "Initial link-inertia estimate; must lie in adaptation.J_bounds."}, sc.initial.J_hat);
    v(Field{"initial", "b_hat", Kind::number, Rule::any, "N·m·s/rad", false, "",
            "Initial link-damping estimate; must lie in adaptation.b_bounds."}, sc.initial.b_hat);
    v(Field{"initial", "state", Kind::state, Rule::any, "rad, rad/s, rad, rad/s", false, "",
            "[q, q_dot, theta, theta_dot] at t = 0."}, sc.initial.state);
    v(Field{"reference", "amplitudes", Kind::list, Rule::any, "rad", false, "",
            "Amplitude of each sine."}, sc.reference.amplitudes);
    v(Field{"reference", "frequencies", Kind::list, Rule::nonnegative, "rad/s", false, "",
            "Angular frequency of each sine; same length as amplitudes."}, sc.reference.frequencies);
    v(Field{"reference", "phases", Kind::list, Rule::any, "rad", false, "",
            "Phase of each sine; empty means all zero; else the same length as amplitudes."}, sc.reference.phases);
    v(Field{"reference", "offset", Kind::number, Rule::any, "rad", false, "",
            "Constant added to the sum of sines."}, sc.reference.offset);
    v(Field{"actuator", "max_torque", Kind::number, Rule::nonnegative, "N·m", true, "",
            "Saturation |u| <= max_torque of the applied motor torque; 0 = no saturation."}, sc.actuator.max_torque);
    v(Field{"disturbance", "link_constant", Kind::number, Rule::any, "N·m", true, "",
            "Constant link-side disturbance torque d_l (d_l on the link equation, d_m on the motor equation)."}, sc.disturbance.link.constant);
    v(Field{"disturbance", "link_step", Kind::number, Rule::any, "N·m", true, "",
            "Step in the link-side disturbance, applied for t >= link_step_time."}, sc.disturbance.link.step);
    v(Field{"disturbance", "link_step_time", Kind::number, Rule::nonnegative, "s", true, "",
            "Time of the link-side step."}, sc.disturbance.link.step_time);
    v(Field{"disturbance", "link_sine_amplitude", Kind::number, Rule::any, "N·m", true, "",
            "Amplitude of a sine in the link-side disturbance."}, sc.disturbance.link.sine_amplitude);
    v(Field{"disturbance", "link_sine_frequency", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "Angular frequency of that sine."}, sc.disturbance.link.sine_frequency);
    v(Field{"disturbance", "motor_constant", Kind::number, Rule::any, "N·m", true, "",
            "Constant motor-side disturbance torque d_m (d_l on the link equation, d_m on the motor equation)."}, sc.disturbance.motor.constant);
    v(Field{"disturbance", "motor_step", Kind::number, Rule::any, "N·m", true, "",
            "Step in the motor-side disturbance, applied for t >= motor_step_time."}, sc.disturbance.motor.step);
    v(Field{"disturbance", "motor_step_time", Kind::number, Rule::nonnegative, "s", true, "",
            "Time of the motor-side step."}, sc.disturbance.motor.step_time);
    v(Field{"disturbance", "motor_sine_amplitude", Kind::number, Rule::any, "N·m", true, "",
            "Amplitude of a sine in the motor-side disturbance."}, sc.disturbance.motor.sine_amplitude);
    v(Field{"disturbance", "motor_sine_frequency", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "Angular frequency of that sine."}, sc.disturbance.motor.sine_frequency);
    v(Field{"sensing", "link_counts", Kind::integer, Rule::nonnegative, "counts/rev", true, "",
            "Link encoder resolution: q is measured as round(q / Delta) Delta, Delta = 2 pi / counts; 0 = exact."}, sc.sensing.link_counts);
    v(Field{"sensing", "motor_counts", Kind::integer, Rule::nonnegative, "counts/rev", true, "",
            "Motor encoder resolution, as link_counts for theta; 0 = exact."}, sc.sensing.motor_counts);
    v(Field{"sensing", "link_noise", Kind::number, Rule::nonnegative, "rad", true, "",
            "Standard deviation of Gaussian noise on the measured q (needs controller.sample_period > 0)."}, sc.sensing.link_noise);
    v(Field{"sensing", "motor_noise", Kind::number, Rule::nonnegative, "rad", true, "",
            "Standard deviation of Gaussian noise on the measured theta (needs controller.sample_period > 0)."}, sc.sensing.motor_noise);
    v(Field{"sensing", "seed", Kind::integer, Rule::nonnegative, "", true, "",
            "Seed of the measurement noise; the same seed gives the same run."}, sc.sensing.seed);
    v(Field{"sensing", "velocity", Kind::choice, Rule::any, "", true, "exact|filtered_difference",
            "Velocities the controller sees: exact (the true q_dot, theta_dot) or filtered_difference (a first-order low-pass of the backward difference of the measured positions; needs controller.sample_period > 0)."}, sc.sensing.velocity);
    v(Field{"sensing", "velocity_cutoff", Kind::number, Rule::positive, "rad/s", true, "",
            "Cut-off of the velocity filter, v_k = a v_(k-1) + (1 - a)(y_k - y_(k-1))/T, a = exp(-cutoff T)."}, sc.sensing.velocity_cutoff);
    v(Field{"sim", "dt", Kind::number, Rule::positive, "s", false, "",
            "RK4 step (with sim.integrator = dopri5: the output grid t_k = k dt of the trace and the summary); must resolve the elastic mode (see x-rules)."}, sc.sim.dt);
    v(Field{"sim", "t_final", Kind::number, Rule::positive, "s", false, "",
            "Final time; t_final/dt must be an integer N."}, sc.sim.t_final);
    v(Field{"sim", "record_every", Kind::integer, Rule::positive, "samples", true, "",
            "The trace keeps every this-th sample (t_0, t_e, t_2e, ...) and the last one; the summary is taken over every sample."}, sc.sim.record_every);
    v(Field{"sim", "integrator", Kind::choice, Rule::any, "", true, "rk4|dopri5",
            "rk4: the classical RK4 at the fixed step dt (the goldens'); dopri5: the Dormand-Prince 5(4) pair with error control (sim.rtol, sim.atol), the trace on the grid t_k = k dt from its dense output, each controller sample a step's end."}, sc.sim.integrator);
    v(Field{"sim", "rtol", Kind::number, Rule::positive, "1", true, "",
            "dopri5: relative tolerance of the local error, in (0, 1); the error of a step is scaled by atol + rtol max(|y_i|)."}, sc.sim.rtol);
    v(Field{"sim", "atol", Kind::number, Rule::positive, "the state's", true, "",
            "dopri5: absolute tolerance of the local error, > 0, in the units of each state."}, sc.sim.atol);
    v(Field{"limits", "max_deflection", Kind::number, Rule::nonnegative, "rad", false, "",
            "Safety limit on |theta - q|; the run stops when a sample exceeds it. 0 disables the limit."}, sc.limits.max_deflection);
    v(Field{"limits", "max_elastic_torque", Kind::number, Rule::nonnegative, "N·m", true, "",
            "Safety limit on |tau_s|; the run stops when a sample exceeds it. 0 disables the limit."}, sc.limits.max_elastic_torque);
    v(Field{"limits", "max_velocity", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "Safety limit on |q_dot| and |theta_dot|; the run stops when a sample exceeds it. 0 disables the limit."}, sc.limits.max_velocity);
    v(Field{"arm", "urdf", Kind::text, Rule::any, "", true, "",
            "URDF file of the links and joints: a path, absolute or relative to the working folder, else looked up in the shipped URDFs and example-robot-data's robots folder."}, sc.arm.urdf);
    v(Field{"arm", "locked_joints", Kind::text, Rule::any, "", true, "",
            "Comma-separated names of URDF joints held at 0 (their bodies merge into the parent), e.g. a gripper's fingers."}, sc.arm.locked_joints);
    v(Field{"arm", "gravity", Kind::number, Rule::nonnegative, "m/s²", true, "",
            "Gravity along -z of the URDF's world."}, sc.arm.gravity);
    v(Field{"arm", "stiffness", Kind::list, Rule::positive, "N·m/rad", true, "",
            "K per joint (known to the controller); empty = each joint's <flexarm:stiffness> in its URDF <transmission>."}, sc.arm.stiffness);
    v(Field{"arm", "joint_damping", Kind::list, Rule::nonnegative, "N·m·s/rad", true, "",
            "D per joint, transmission damping in tau_s = K (theta - q) + D (theta_dot - q_dot); empty = each joint's <flexarm:joint_damping> in its URDF <transmission>, else 0."}, sc.arm.joint_damping);
    v(Field{"arm", "motor_inertia", Kind::list, Rule::positive, "kg·m²", true, "",
            "J_m per joint: rotor inertia reflected through the gear, N² J_rotor (in the motor equation, not Pinocchio's armature); empty = drake:gear_ratio² × drake:rotor_inertia of each joint's URDF <transmission>."}, sc.arm.motor_inertia);
    v(Field{"arm", "motor_damping", Kind::list, Rule::nonnegative, "N·m·s/rad", true, "",
            "B_m per joint; empty = each joint's <flexarm:motor_damping> in its URDF <transmission>, else 0."}, sc.arm.motor_damping);
    v(Field{"arm", "link_damping", Kind::list, Rule::nonnegative, "N·m·s/rad", true, "",
            "B_l per joint, link-side viscous friction (estimated by the controller); empty = the URDF's <dynamics damping>."}, sc.arm.link_damping);
    v(Field{"arm", "initial_q", Kind::list, Rule::any, "rad", true, "",
            "q(0) per joint, at rest; theta(0) = q(0) + K^-1 g(q(0)), the static equilibrium; empty = 0."}, sc.arm.initial_q);
    v(Field{"arm", "reference_offset", Kind::list, Rule::any, "rad", true, "",
            "q_d,j(t) = reference_offset[j] + reference_scale[j] r(t), r the [reference] signal; empty = 0."}, sc.arm.reference_offset);
    v(Field{"arm", "reference_scale", Kind::list, Rule::any, "1", true, "",
            "See reference_offset; empty = 1 for every joint."}, sc.arm.reference_scale);
    v(Field{"arm", "k_pm", Kind::list, Rule::positive, "N·m/rad", true, "",
            "Motor servo proportional gain per joint; empty = controller.k_pm for every joint."}, sc.arm.k_pm);
    v(Field{"arm", "k_dm", Kind::list, Rule::nonnegative, "N·m·s/rad", true, "",
            "Motor servo derivative gain per joint; empty = controller.k_dm for every joint."}, sc.arm.k_dm);
    v(Field{"arm", "estimate_scale", Kind::number, Rule::positive, "1", true, "",
            "Initial estimates a_hat(0) = estimate_scale × the URDF's inertial parameters and × the link damping (when initial_estimates is empty)."}, sc.arm.estimate_scale);
    v(Field{"arm", "initial_estimates", Kind::list, Rule::any, "kg, kg·m, kg·m², N·m·s/rad", true, "",
            "a_hat(0), 11 per joint: 10 per body [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] (Pinocchio's order, inertia about the joint frame) for every body, then B_l per joint; leakage pulls toward it."}, sc.arm.initial_estimates);
    v(Field{"arm", "estimate_min", Kind::list, Rule::any, "kg, kg·m, kg·m², N·m·s/rad", true, "",
            "Lower projection bounds, 11 per joint as initial_estimates; empty = 0 for m, I_xx, I_yy, I_zz and B_l, no bound for the others."}, sc.arm.estimate_min);
    v(Field{"arm", "estimate_max", Kind::list, Rule::any, "kg, kg·m, kg·m², N·m·s/rad", true, "",
            "Upper projection bounds, 11 per joint as initial_estimates; empty = none."}, sc.arm.estimate_max);
    v(Field{"arm", "physical_consistency", Kind::choice, Rule::any, "", true, "off|pseudo_inertia",
            "Keep each body's estimates physically consistent: pseudo_inertia projects them after every step (after the box) onto the nearest positive-definite pseudo-inertia [[tr(I)/2 - I, m c], [m c^T, m]] (m > 0, inertia about the centre of mass positive definite with the triangle inequalities; ADMM, then an eigenvalue clip); off = the box only."}, sc.arm.physical_consistency);
    v(Field{"link", "cost_error", Kind::number, Rule::nonnegative, "1/(rad²·s)", true, "",
            "Q_q, weight of the hub error e^2 in the composite index J_c."}, sc.link.cost_error);
    v(Field{"link", "cost_modal", Kind::number, Rule::nonnegative, "1/(J·s)", true, "",
            "Q_eta = cost_modal diag(omega_i^2): eta^T Q_eta eta is cost_modal times twice the modal strain energy."}, sc.link.cost_modal);
    v(Field{"link", "cost_modal_rate", Kind::number, Rule::nonnegative, "1/(J·s)", true, "",
            "Q_d = cost_modal_rate I: eta_dot^T Q_d eta_dot is cost_modal_rate times twice the modal kinetic energy."}, sc.link.cost_modal_rate);
    v(Field{"link", "cost_effort", Kind::number, Rule::nonnegative, "1/(N²·m²·s)", true, "",
            "R, weight of the hub torque u^2 in J_c."}, sc.link.cost_effort);
    v(Field{"link", "design_modes", Kind::integer, Rule::nonnegative, "1", true, "",
            "Modes of the design model, at most plant.modes (0 = plant.modes): the shaper is tuned on it, and the plant's modes above it are the omitted ones whose energy the summary reports (spillover)."}, sc.link.design_modes);
    v(Field{"link", "shaper", Kind::choice, Rule::any, "", true, "none|zv|zvd",
            "Input shaper on the reference: none, zv (two impulses) or zvd (three impulses) cancelling the mode at shaper_frequency."}, sc.link.shaper);
    v(Field{"link", "shaper_frequency", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "Undamped frequency of the mode the shaper cancels; 0 = the design model's first frequency on its hub."}, sc.link.shaper_frequency);
    v(Field{"link", "shaper_damping", Kind::number, Rule::nonnegative, "1", true, "",
            "Damping ratio the shaper assumes for that mode (< 1)."}, sc.link.shaper_damping);
    v(Field{"link", "notch", Kind::choice, Rule::any, "", true, "none|command",
            "Notch filter on the hub torque command (after the controller, its hold and delay, before the saturation): none or command. On the command it keeps every source of torque (reference, feedback of noise) from driving the mode at notch_frequency; it also removes the collocated loop's own damping of that mode (docs/flexible_link.md)."}, sc.link.notch);
    v(Field{"link", "notch_frequency", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "Centre of the notch; 0 = the design model's first frequency on its hub."}, sc.link.notch_frequency);
    v(Field{"link", "notch_zero_damping", Kind::number, Rule::nonnegative, "1", true, "",
            "zeta_z of N(s) = (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2): the gain at w is zeta_z / zeta_p (0 = full notch); < notch_pole_damping."}, sc.link.notch_zero_damping);
    v(Field{"link", "notch_pole_damping", Kind::number, Rule::positive, "1", true, "",
            "zeta_p of the notch, its width: a full notch (zeta_z = 0) is -3 dB at w (sqrt(1 + zeta_p^2) +- zeta_p), a band 2 zeta_p w wide."}, sc.link.notch_pole_damping);
    v(Field{"link", "prefilter_order", Kind::integer, Rule::nonnegative, "1", true, "",
            "Order of a Butterworth low-pass on the reference (after the shaper), 1 to 4; 0 = none. The controller tracks the filtered reference and its derivatives, the filter starting at rest at the hub's initial angle."}, sc.link.prefilter_order);
    v(Field{"link", "prefilter_cutoff", Kind::number, Rule::nonnegative, "rad/s", true, "",
            "The prefilter's -3 dB frequency (> 0 when prefilter_order > 0)."}, sc.link.prefilter_cutoff);
    v(Field{"link", "measurement", Kind::choice, Rule::any, "", true, "hub|tip",
            "The angle the controller measures and feeds back (sensing.link_* act on it): hub = q, the collocated hub encoder; tip = q + w(L)/L, the tip's angle seen from the hub (non-collocated: the tip transfer function has non-minimum-phase zeros, and the hub law's gains can destabilise the loop; flexarm analyze shows both)."}, sc.link.measurement);
    v(Field{"link", "strain_gain", Kind::number, Rule::any, "1", true, "",
            "k_eps of direct strain feedback (plant.drive = rigid): a strain gauge at the link's root reads the root moment M = EI w''(0), and the hub torque gets k_eps M added to the outer loop's (the trace's strain_feedback column). The energy V = E + k_eps E_beam + (1/2) k_q e^2 of the loop with its estimates frozen falls for any k_eps > -1; k_eps > 0 damps the modes. 0 = off; must be > -1 (docs/flexible_link.md)."}, sc.link.strain_gain);
    v(Field{"link", "payload", Kind::choice, Rule::any, "", true, "off|estimate",
            "estimate: the unknown tip mass is estimated on line, J_hat = J_0 + L^2 m_hat (J_0 = J_h + rho A L^3/3 + J_t known) with m_hat' = -gamma_m L^2 q_r'' s projected onto payload_bounds (adaptation.gamma_J, J_bounds and initial.J_hat are then unused); off: J_hat is estimated as a whole."}, sc.link.payload);
    v(Field{"link", "gamma_m", Kind::number, Rule::nonnegative, "kg·s²/(m²·rad²)", true, "",
            "Gain of the tip-mass law m_hat' = -gamma_m L^2 q_r'' s (the J_hat law with gamma_J = gamma_m L^4)."}, sc.link.gamma_m);
    v(Field{"link", "payload_bounds", Kind::bounds, Rule::nonnegative, "kg", true, "",
            "[min, max] projection interval of m_hat; 0 <= min <= max; the true tip mass should lie in it."}, Bounds<D>{sc.link.payload_min, sc.link.payload_max});
    v(Field{"link", "payload_initial", Kind::number, Rule::nonnegative, "kg", true, "",
            "m_hat(0), in payload_bounds."}, sc.link.payload_initial);
}

}  // namespace flexarm
