// The parameter structs of a scenario, one per section of spec/schema/scenario.schema.json.
// Units are SI. Each field's key, unit, rule and description live in one table: core/describe.hpp.
// The member initialisers are the defaults (the lesson's values; every core-v2 option off).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace flexarm {

/// [plant] J_l q'' + b_l q' + F_l tanh(q'/v_c) = tau_s + d_l,
///         J_m theta'' + b_m theta' + F_m tanh(theta'/v_c) + tau_s = u + d_m,
///         tau_s = K (theta - q) + D (theta' - q').
struct PlantParameters {
    std::string kind{"flexible_joint_1"};
    double link_inertia{0.35};      ///< J_l [kg·m²]
    double link_damping{0.08};      ///< b_l [N·m·s/rad]
    double motor_inertia{0.05};     ///< J_m [kg·m²]
    double motor_damping{0.03};     ///< b_m [N·m·s/rad]
    double stiffness{40.0};         ///< K [N·m/rad]
    double joint_damping{0.0};      ///< D [N·m·s/rad]
    double link_coulomb{0.0};       ///< F_l [N·m]
    double motor_coulomb{0.0};      ///< F_m [N·m]
    double coulomb_velocity{0.01};  ///< v_c [rad/s]
    // plant.kind = "flexible_link" (plant/flexible_link.hpp): a slender link on a hub, r clamped modes.
    double beam_length{0.381};       ///< L [m]
    double beam_mass{0.065};         ///< rho A L [kg]
    double beam_EI{0.1033};          ///< flexural rigidity EI [N·m²]
    double beam_thickness{0.0};      ///< for the root strain (thickness / 2) w''(0) [m]; 0 = not recorded
    double tip_mass{0.0};            ///< payload at x = L [kg]
    double tip_inertia{0.0};         ///< payload rotary inertia about its centre [kg·m²]
    double hub_inertia{2.08e-3};     ///< hub and drive, at the output shaft [kg·m²]
    double hub_damping{0.015};       ///< viscous friction at the hub [N·m·s/rad]
    long long modes{3};              ///< r, modes simulated
    double modal_damping{0.01};      ///< zeta of every mode
    /// "rigid": the drive turns the hub directly; "elastic": a motor (motor_inertia, motor_damping) turns
    /// it through the joint spring (stiffness, joint_damping), the link behind an elastic joint.
    std::string drive{"rigid"};
};

/// [controller] the controller (controller.kind, control/registry.hpp): the two-loop adaptive controller, its own
/// model of the plant, the keys other kinds add, and its sampling.
struct ControllerParameters {
    std::string kind{"two_loop_adaptive"};
    double lambda{3.0};  ///< [1/s]
    double k_s{5.0};     ///< [N·m·s/rad]
    double k_pm{120.0};  ///< [N·m/rad]
    double k_dm{4.0};    ///< [N·m·s/rad]
    std::string inner_loop{"servo"};
    double k_z1{20.0};  ///< [1/s] backstepping: torque-error gain
    double k_z2{20.0};  ///< [1/s] backstepping: torque-rate-error gain
    std::optional<double> stiffness{};      ///< nominal K [N·m/rad]; empty = the plant's ("plant")
    std::optional<double> motor_inertia{};  ///< nominal J_m [kg·m²]; empty = the plant's
    std::optional<double> motor_damping{};  ///< nominal b_m [N·m·s/rad]; empty = the plant's
    double sample_period{0.0};              ///< [s]; 0 = continuous
    long long delay_samples{0};
    double k_v{2.0};  ///< [N·m·s/rad] composite (control/composite.hpp): fast damping of theta' - q'
};

/// [adaptation] a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0)), a = [J_l, b_l].
struct AdaptationParameters {
    double gamma_J{0.40};
    double gamma_b{0.15};
    double J_min{0.05}, J_max{2.0};  ///< [kg·m²]
    double b_min{0.0}, b_max{2.0};   ///< [N·m·s/rad]
    std::string projection{"box"};
    double leakage{0.0};     ///< sigma [1/s]
    double J_nominal{0.18};  ///< a_0 of J_hat [kg·m²]
    double b_nominal{0.02};  ///< a_0 of b_hat [N·m·s/rad]
    std::string on_saturation{"freeze"};
    std::string stiffness{"known"};  ///< "known": the law uses the model's K; "estimate": K_hat on line
    double gamma_K{2.0e4};           ///< [1/(s·rad²)] gain of the K_hat law
    double stiffness_filter{20.0};   ///< a of H(s) = a/(s + a) [rad/s]
    double gamma_rho{0.1};    ///< backstepping: gain of rho_hat, the estimate of 1/J_l
    double gamma_beta{0.01};  ///< backstepping: gain of beta_hat, the estimate of b_l/J_l
};

/// [initial] [q, q', theta, theta'] and the two estimates at t = 0.
struct InitialCondition {
    double J_hat{0.18};
    double b_hat{0.02};
    std::array<double, 4> state{0.0, 0.0, 0.0, 0.0};
};

/// [reference] q_d(t) = offset + sum_i amplitudes[i] sin(frequencies[i] t + phases[i]).
struct ReferenceParameters {
    std::vector<double> amplitudes{0.5, 0.2};   ///< [rad]
    std::vector<double> frequencies{1.2, 0.4};  ///< [rad/s]
    std::vector<double> phases{};               ///< [rad]; empty = all zero
    double offset{0.0};                         ///< [rad]
};

/// [actuator] |u| <= max_torque; 0 = no saturation.
struct ActuatorParameters {
    double max_torque{0.0};  ///< [N·m]
};

/// One side's disturbance torque d(t) = constant + step H(t - step_time) + A sin(w t) [N·m].
struct DisturbanceSide {
    double constant{0.0};
    double step{0.0};
    double step_time{0.0};  ///< [s]
    double sine_amplitude{0.0};
    double sine_frequency{0.0};  ///< [rad/s]
};

/// [disturbance] d_l on the link equation, d_m on the motor equation.
struct DisturbanceParameters {
    DisturbanceSide link{}, motor{};
};

/// [sensing] what the controller measures.
struct SensingParameters {
    long long link_counts{0};   ///< link encoder counts per revolution; 0 = exact
    long long motor_counts{0};  ///< motor encoder counts per revolution; 0 = exact
    double link_noise{0.0};     ///< [rad] standard deviation
    double motor_noise{0.0};    ///< [rad] standard deviation
    long long seed{1};
    std::string velocity{"exact"};
    double velocity_cutoff{200.0};  ///< [rad/s]
};

/// [sim] the grid t_k = k dt, k = 0..N.
struct SimSettings {
    double dt{5.0e-4};     ///< [s]
    double t_final{12.0};  ///< [s]
    long long record_every{1};  ///< the trace keeps t_0, t_e, t_2e, ... and t_N; the summary uses every sample
    std::string integrator{"rk4"};  ///< "rk4": fixed steps of dt; "dopri5": error-controlled, dt the output grid
    double rtol{1e-6};              ///< dopri5's relative tolerance, in (0, 1)
    double atol{1e-9};              ///< dopri5's absolute tolerance, > 0
};

/// [limits] safety limits; 0 = off. The run stops at the first sample that exceeds one.
struct Limits {
    double max_deflection{0.0};      ///< |theta - q| [rad]
    double max_elastic_torque{0.0};  ///< |tau_s| [N·m]
    double max_velocity{0.0};        ///< |q'|, |theta'| [rad/s]
};

/// [arm] the n-joint elastic-joint arm (plant.kind = "flexible_joint"; docs/arm.md), links from a URDF:
///   M(q) q'' + C(q, q') q' + g(q) + B_l q' = tau_s + d_l,   J_m theta'' + B_m theta' + tau_s = u + d_m,
///   tau_s = K (theta - q) + D (theta' - q').  Lists have one entry per joint (empty: the default).
struct ArmParameters {
    std::string urdf{};                         ///< URDF file
    std::string locked_joints{};                ///< comma-separated joints held at 0
    double gravity{9.81};                       ///< [m/s²] along -z of the URDF's world
    std::vector<double> stiffness{};            ///< K [N·m/rad]
    std::vector<double> joint_damping{};        ///< D [N·m·s/rad]; empty = 0
    std::vector<double> motor_inertia{};        ///< J_m, reflected to the joint [kg·m²]
    std::vector<double> motor_damping{};        ///< B_m [N·m·s/rad]; empty = 0
    std::vector<double> link_damping{};         ///< B_l [N·m·s/rad]; empty = the URDF's damping
    std::vector<double> initial_q{};            ///< q(0) [rad]; empty = 0
    std::vector<double> reference_offset{};     ///< [rad]; empty = 0
    std::vector<double> reference_scale{};      ///< empty = 1
    std::vector<double> k_pm{};                 ///< [N·m/rad]; empty = controller.k_pm
    std::vector<double> k_dm{};                 ///< [N·m·s/rad]; empty = controller.k_dm
    double estimate_scale{1.0};                 ///< a_hat(0) = scale × the URDF's parameters
    std::vector<double> initial_estimates{};    ///< a_hat(0), 11 n entries; empty = estimate_scale rule
    std::vector<double> estimate_min{};         ///< 11 n entries; empty = the default bounds
    std::vector<double> estimate_max{};         ///< 11 n entries; empty = no upper bound
    std::string physical_consistency{"off"};    ///< off | pseudo_inertia
};

/// [link] what the flexible link's controller assumes and how its runs are scored (plant.kind =
/// "flexible_link"; docs/flexible_link.md): the composite index
///   J_c = int_0^T (Q_q e^2 + eta^T Q_eta eta + eta'^T Q_d eta' + R u^2) dt,
///   Q_q = cost_error, Q_eta = cost_modal K_eta, Q_d = cost_modal_rate I, R = cost_effort.
struct LinkControlParameters {
    double cost_error{1.0};        ///< Q_q [1/(rad²·s)]
    double cost_modal{1.0};        ///< Q_eta = cost_modal diag(omega_i^2): twice the modal strain energy [1/(J·s)]
    double cost_modal_rate{1.0};   ///< Q_d = cost_modal_rate I: twice the modal kinetic energy [1/(J·s)]
    double cost_effort{1.0};       ///< R [1/(N²·m²·s)]
    long long design_modes{0};     ///< modes of the design model (shaper tuning, the omitted-mode energy); 0 = plant.modes
    std::string shaper{"none"};    ///< input shaper on the reference: none, zv, zvd
    double shaper_frequency{0.0};  ///< [rad/s] the mode the shaper cancels; 0 = the design model's first mode on its hub
    double shaper_damping{0.0};    ///< damping ratio the shaper assumes
    // Filters (sim/link_filters.hpp), continuous-time, integrated by RK4 with the plant.
    std::string notch{"none"};           ///< notch on the hub torque command: none, command
    double notch_frequency{0.0};         ///< [rad/s] the notch's centre; 0 = the design model's first mode on its hub
    double notch_zero_damping{0.0};      ///< zeta_z of (s^2 + 2 zeta_z w s + w^2) / (s^2 + 2 zeta_p w s + w^2); gain at w = zeta_z / zeta_p
    double notch_pole_damping{0.5};      ///< zeta_p (> zeta_z), the notch's width
    long long prefilter_order{0};        ///< Butterworth low-pass on the reference: order 1 to 4; 0 = none
    double prefilter_cutoff{0.0};        ///< [rad/s] its -3 dB frequency (> 0 when prefilter_order > 0)
    std::string measurement{"hub"};      ///< the angle the controller feeds back: hub (q, collocated) or tip (q + w(L)/L)
    double strain_gain{0.0};             ///< k_eps of direct strain feedback, u += k_eps EI w''(0) (> -1; 0 = off; rigid drive)
    // Adaptive payload (docs/flexible_link.md): J_hat = J_0 + L^2 m_hat, m_hat' = Proj(-gamma_m L^2 q_r'' s).
    std::string payload{"off"};          ///< off: J_hat estimated as a whole (adaptation.*); estimate: the tip mass m_hat
    double gamma_m{1.0};                 ///< [kg·s²/(m²·rad²)] gain of the m_hat law
    double payload_min{0.0}, payload_max{0.5};  ///< [kg] projection interval of m_hat
    double payload_initial{0.0};         ///< [kg] m_hat(0)
};

constexpr long long kMaxSteps = 50000000;     ///< N <= this
constexpr long long kMaxSamples = 10000001;  ///< N + 1 recorded samples <= this

/// A complete scenario. Construct, then call validate() once; the simulator trusts it after that.
struct Scenario {
    std::string name{"benchmark"};
    std::string description{};
    PlantParameters plant{};
    ControllerParameters controller{};
    AdaptationParameters adaptation{};
    InitialCondition initial{};
    ReferenceParameters reference{};
    ActuatorParameters actuator{};
    DisturbanceParameters disturbance{};
    SensingParameters sensing{};
    SimSettings sim{};
    Limits limits{};
    ArmParameters arm{};
    LinkControlParameters link{};

    /// N = round(t_final / dt).
    long long steps() const;
    /// Plant steps per controller sample (sample_period / dt); 0 when control is continuous.
    long long steps_per_sample() const;
    /// Throws ValidationError naming the first key that breaks a rule (core/validate.hpp).
    void validate() const;
};

}  // namespace flexarm
