// The lesson's two-loop adaptive controller (§4, §5, §9), with the core-v2 options: its own model of
// the plant (nominal K, J_m, b_m), sigma-leakage toward a_0, box projection, freezing under
// saturation, and the motor-acceleration feed-forward inner loop.
//   e = q - q_d,  q_dot_r = q_d' - lambda e,  q_ddot_r = q_d'' - lambda e',  s = q' - q_dot_r
//   tau_s_d = J_hat q_ddot_r + b_hat q_dot_r - k_s s,   theta_d = q + tau_s_d / K'
//   u = K' (theta - q) - k_pm (theta - theta_d) - k_dm (theta' - q_dot_r)  [+ J_m' q_ddot_r + b_m' q_dot_r]
//   a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0)),  Y = [q_ddot_r, q_dot_r],  a = [J_l, b_l]
// (primes on K, J_m, b_m: the controller's model). State: the estimates [J_hat, b_hat] (2).
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "../core/parameters.hpp"
#include "../reference.hpp"
#include "../sensing/sensor.hpp"
#include "../sim/signals.hpp"
#include "projection.hpp"

namespace flexarm {

/// Model of the controller: gains, its model of the plant, and the adaptation law.
struct TwoLoopAdaptive {
    static constexpr int nx = 2;
    using State = Eigen::Matrix<double, nx, 1>;
    enum Index : int { kJHat = 0, kBHat = 1 };

    double lambda, k_s, k_pm, k_dm;
    double K, J_m, b_m;  ///< the controller's model of the plant
    bool feedforward;
    double gamma_J, gamma_b, sigma, J_0, b_0;
    BoxSet<2> box;
    bool freeze_on_saturation;

    TwoLoopAdaptive(const ControllerParameters& c, const AdaptationParameters& a, const PlantParameters& plant)
        : lambda(c.lambda), k_s(c.k_s), k_pm(c.k_pm), k_dm(c.k_dm), K(c.stiffness.value_or(plant.stiffness)),
          J_m(c.motor_inertia.value_or(plant.motor_inertia)), b_m(c.motor_damping.value_or(plant.motor_damping)),
          feedforward(c.inner_loop == "servo_feedforward"), gamma_J(a.gamma_J), gamma_b(a.gamma_b), sigma(a.leakage),
          J_0(a.J_nominal), b_0(a.b_nominal), box{{a.J_min, a.b_min}, {a.J_max, a.b_max}},
          freeze_on_saturation(a.on_saturation == "freeze") {}
};

/// Every signal of the controller at one instant.
struct ControlOutput {
    double error{0};           ///< e = q_m - q_d [rad] (from the measurement)
    double q_dot_r{0};         ///< [rad/s]
    double q_ddot_r{0};        ///< [rad/s²]
    double filtered_error{0};  ///< s [rad/s]
    double desired_torque{0};  ///< tau_s_d [N·m]
    double theta_d{0};         ///< virtual motor command [rad]
    double motor_torque{0};    ///< commanded u [N·m]
    TwoLoopAdaptive::State rate{TwoLoopAdaptive::State::Zero()};  ///< projected a_hat' (before any freeze)
};

/// The outer loop both one-joint adaptive laws share (the two-loop and the composite law; `Law` has
/// lambda and k_s): e = q - q_d, q_dot_r = q_d' - lambda e, q_ddot_r = q_d'' - lambda e',
/// s = q' - q_dot_r, desired torque J_hat q_ddot_r + b_hat q_dot_r - k_s s.
template <typename Law, typename State>
inline void outer_loop(const Law& c, const ReferenceSample& r, const Measurement& m, const State& a_hat, ControlOutput& out) {
    out.error = m.q - r.q;
    const double e_dot = m.q_dot - r.q_dot;
    out.q_dot_r = r.q_dot - c.lambda * out.error;
    out.q_ddot_r = r.q_ddot - c.lambda * e_dot;
    out.filtered_error = m.q_dot - out.q_dot_r;
    out.desired_torque = a_hat[0] * out.q_ddot_r + a_hat[1] * out.q_dot_r - c.k_s * out.filtered_error;
}

/// Their adaptation law with leakage, projected onto the box (`Law` has gamma_J, gamma_b, sigma, J_0,
/// b_0, box): a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0)), Y = [q_ddot_r, q_dot_r], from the
/// signals outer_loop wrote into out.
template <typename Law, typename State>
inline void adaptation_rate(const Law& c, const State& a_hat, ControlOutput& out) {
    const double s = out.filtered_error;
    out.rate[0] = -c.gamma_J * out.q_ddot_r * s;
    out.rate[1] = -c.gamma_b * out.q_dot_r * s;
    if (c.sigma != 0.0) {
        out.rate[0] -= c.sigma * c.gamma_J * (a_hat[0] - c.J_0);
        out.rate[1] -= c.sigma * c.gamma_b * (a_hat[1] - c.b_0);
    }
    project_rate(c.box, a_hat, out.rate);
}

/// (model, the stiffness the law uses, q_d(t), measurement, a_hat[2]) => (signals, u, projected a_hat').
/// K is the model's c.K, or an on-line estimate (control/stiffness_estimator.hpp).
inline void control(const TwoLoopAdaptive& c, double K, const ReferenceSample& r, const Measurement& m,
                    const TwoLoopAdaptive::State& a_hat, ControlOutput& out) {
    outer_loop(c, r, m, a_hat, out);
    const double tau_s = K * (m.theta - m.q);
    out.theta_d = m.q + out.desired_torque / K;
    out.motor_torque = tau_s - c.k_pm * (m.theta - out.theta_d) - c.k_dm * (m.theta_dot - out.q_dot_r);
    if (c.feedforward) out.motor_torque += c.J_m * out.q_ddot_r + c.b_m * out.q_dot_r;
    adaptation_rate(c, a_hat, out);
}

/// (model, q_d(t), measurement, a_hat[2]) => (signals, u, projected a_hat') with the model's K.
inline void control(const TwoLoopAdaptive& c, const ReferenceSample& r, const Measurement& m, const TwoLoopAdaptive::State& a_hat,
                    ControlOutput& out) {
    control(c, c.K, r, m, a_hat, out);
}

/// (model, a_hat[2]) => a_hat clamped into the box, after every continuous step.
inline void post_step(const TwoLoopAdaptive& c, TwoLoopAdaptive::State& a_hat) { clamp_into(c.box, a_hat); }

/// (model, a_hat[2], rate, T) => a_hat after one controller sample: Proj(a_hat + T rate) (sampled control).
inline void sampled_update(const TwoLoopAdaptive& c, TwoLoopAdaptive::State& a_hat, const TwoLoopAdaptive::State& rate, double T) {
    a_hat += T * rate;
    clamp_into(c.box, a_hat);
}

/// The controller's slots in the signal buffer.
struct ControllerSignals {
    std::size_t J_hat, b_hat, filtered_error, desired_torque, motor_torque;
    explicit ControllerSignals(SignalLayout& l)
        : J_hat(l.add("J_hat", "kg·m²")), b_hat(l.add("b_hat", "N·m·s/rad")), filtered_error(l.add("filtered_error", "rad/s")),
          desired_torque(l.add("desired_torque", "N·m")), motor_torque(l.add("motor_torque", "N·m")) {}
    /// (a_hat, signals) => signal buffer.
    void write(const TwoLoopAdaptive::State& a_hat, const ControlOutput& c, double* sig) const {
        sig[J_hat] = a_hat[0];
        sig[b_hat] = a_hat[1];
        sig[filtered_error] = c.filtered_error;
        sig[desired_torque] = c.desired_torque;
        sig[motor_torque] = c.motor_torque;
    }
};

}  // namespace flexarm
