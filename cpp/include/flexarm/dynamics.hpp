// Flexible-joint plant and the closed-loop derivative (lesson §4).
#pragma once

#include "controller.hpp"
#include "parameters.hpp"
#include "state.hpp"

namespace flexarm {

/// Link and motor accelerations [rad/s²] of the plant for motor torque u [N·m].
template <typename Scalar = double>
struct PlantAcceleration {
    Scalar q_ddot{0}, theta_ddot{0};
};

/// (plant, q, q', theta, theta', u) => (q'', theta'').
template <typename Scalar = double>
PlantAcceleration<Scalar> plant_dynamics(const PlantParameters& p, Scalar q, Scalar q_dot, Scalar theta, Scalar theta_dot,
                                         Scalar u) {
    const Scalar tau_s = p.stiffness * (theta - q);
    return {(tau_s - p.link_damping * q_dot) / p.link_inertia, (u - p.motor_damping * theta_dot - tau_s) / p.motor_inertia};
}

/// Stored energy of the plant: link and motor kinetic energy plus the spring's [J].
template <typename Scalar = double>
Scalar plant_energy(const PlantParameters& p, const State<Scalar>& x) {
    const Scalar d = x[kTheta] - x[kQ];
    return 0.5 * (p.link_inertia * x[kQDot] * x[kQDot] + p.motor_inertia * x[kThetaDot] * x[kThetaDot] + p.stiffness * d * d);
}

/// (scenario, q_d(t), x) => x'. `out`, when given, receives the controller's signals.
template <typename Scalar = double>
State<Scalar> closed_loop_derivative(const Scenario& sc, const ReferenceSample<Scalar>& r, const State<Scalar>& x,
                                     ControlOutput<Scalar>* out = nullptr) {
    const ControlOutput<Scalar> c = controller<Scalar>(sc, r, x);
    const PlantAcceleration<Scalar> a = plant_dynamics<Scalar>(sc.plant, x[kQ], x[kQDot], x[kTheta], x[kThetaDot], c.motor_torque);
    if (out) *out = c;
    return {x[kQDot], a.q_ddot, x[kThetaDot], a.theta_ddot, c.J_hat_rate, c.b_hat_rate};
}

}  // namespace flexarm
