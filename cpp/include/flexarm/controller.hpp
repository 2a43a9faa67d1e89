// Adaptive outer loop and motor-side servo (lesson §4, §5).
#pragma once

#include "parameters.hpp"
#include "projection.hpp"
#include "reference.hpp"
#include "state.hpp"

namespace flexarm {

/// Every signal of the controller at one instant.
template <typename Scalar = double>
struct ControlOutput {
    Scalar q_ref{0};            ///< q_d [rad]
    Scalar error{0};            ///< e = q - q_d [rad]
    Scalar q_dot_r{0};          ///< q_d' - lambda e [rad/s]
    Scalar q_ddot_r{0};         ///< q_d'' - lambda e' [rad/s²]
    Scalar filtered_error{0};   ///< s = q' - q_dot_r [rad/s]
    Scalar elastic_torque{0};   ///< tau_s = K (theta - q) [N·m]
    Scalar desired_torque{0};   ///< tau_s_d = J_hat q_ddot_r + b_hat q_dot_r - k_s s [N·m]
    Scalar theta_d{0};          ///< virtual motor command q + tau_s_d / K [rad]
    Scalar motor_torque{0};     ///< u [N·m]
    Scalar J_hat_rate{0};       ///< projected J_hat' [kg·m²/s]
    Scalar b_hat_rate{0};       ///< projected b_hat' [N·m·s/rad/s]
};

/// (scenario, q_d(t), x) => (e, s, tau_s, tau_s_d, theta_d, u, projected estimate rates).
template <typename Scalar = double>
ControlOutput<Scalar> controller(const Scenario& sc, const ReferenceSample<Scalar>& r, const State<Scalar>& x) {
    const Gains& g = sc.controller;
    const AdaptationParameters& a = sc.adaptation;
    const double K = sc.plant.stiffness;
    ControlOutput<Scalar> c;
    c.q_ref = r.q;
    c.error = x[kQ] - r.q;
    const Scalar e_dot = x[kQDot] - r.q_dot;
    c.q_dot_r = r.q_dot - g.lambda * c.error;
    c.q_ddot_r = r.q_ddot - g.lambda * e_dot;
    c.filtered_error = x[kQDot] - c.q_dot_r;
    c.elastic_torque = K * (x[kTheta] - x[kQ]);
    c.desired_torque = x[kJHat] * c.q_ddot_r + x[kBHat] * c.q_dot_r - g.k_s * c.filtered_error;
    c.theta_d = x[kQ] + c.desired_torque / K;
    c.motor_torque = c.elastic_torque - g.k_pm * (x[kTheta] - c.theta_d) - g.k_dm * (x[kThetaDot] - c.q_dot_r);
    c.J_hat_rate = projection<Scalar>(x[kJHat], -a.gamma_J * c.q_ddot_r * c.filtered_error, a.J_min, a.J_max);
    c.b_hat_rate = projection<Scalar>(x[kBHat], -a.gamma_b * c.q_dot_r * c.filtered_error, a.b_min, a.b_max);
    return c;
}

}  // namespace flexarm
