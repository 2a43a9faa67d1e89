// Adaptive backstepping through the joint (controller.inner_loop = "backstepping"; derivation in
// docs/analysis.md, "A provably stable inner loop"). States q, q', tau = K(theta - q), tau' =
// K(theta' - q'); K, J_m, b_m known, J_l and b_l unknown. With q'' = rho tau - beta q'
// (rho = 1/J_l, beta = b_l/J_l):
//   step 1 (the lesson's outer loop): tau_d = J_hat q_r'' + b_hat q_r' - k_s s, a_hat' = -Gamma Y s;
//   step 2: z1 = tau - tau_d, tau_d' = A1 + B1 q'', B1 = -(lambda J_hat + k_s),
//           alpha1 = A1 + B1 (rho_hat tau - beta_hat q') - k1 z1 - s, z2 = tau' - alpha1;
//   step 3: u = b_m theta' + tau + (J_m/K) [D + c2 (rho_hat tau - beta_hat q') - k2 z2 - z1],
//           D = the part of alpha1' that does not contain q'', c2 = K + d alpha1/d q';
//           rho_hat' = -gamma_rho g tau, beta_hat' = gamma_beta g q', g = z1 B1 + z2 c2.
// Then V = J_l s²/2 + a_tilde' Gamma^-1 a_tilde/2 + z1²/2 + z2²/2 + rho_tilde²/(2 gamma_rho) +
// beta_tilde²/(2 gamma_beta) has V' = -(k_s + b_l) s² - k1 z1² - k2 z2² exactly. alpha1 and its
// partial derivatives come from one forward-mode automatic differentiation (Eigen's AutoDiff).
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "../core/parameters.hpp"
#include "../sensing/sensor.hpp"
#include "two_loop_adaptive.hpp"

namespace flexarm {

/// q_d and its first four derivatives at t [rad, rad/s, ..., rad/s⁴].
inline Eigen::Matrix<double, 5, 1> reference_derivatives(const ReferenceParameters& r, double t) {
    Eigen::Matrix<double, 5, 1> d;
    d << r.offset, 0.0, 0.0, 0.0, 0.0;
    const bool phased = !r.phases.empty();
    for (std::size_t i = 0; i < r.amplitudes.size(); ++i) {
        const double a = r.amplitudes[i], w = r.frequencies[i];
        const double arg = w * t + (phased ? r.phases[i] : 0.0);
        const double sn = std::sin(arg), cs = std::cos(arg);
        d[0] += a * sn;
        d[1] += a * w * cs;
        d[2] -= a * w * w * sn;
        d[3] -= a * w * w * w * cs;
        d[4] += a * w * w * w * w * sn;
    }
    return d;
}

struct Backstepping {
    static constexpr int nx = 4;  ///< [J_hat, b_hat, rho_hat, beta_hat]
    using State = Eigen::Matrix<double, nx, 1>;

    double lambda, k_s, k1, k2;
    double K, J_m, b_m;  ///< the controller's model (known)
    double gamma_J, gamma_b, gamma_rho, gamma_beta;

    Backstepping(const ControllerParameters& c, const AdaptationParameters& a, const PlantParameters& plant)
        : lambda(c.lambda), k_s(c.k_s), k1(c.k_z1), k2(c.k_z2), K(c.stiffness.value_or(plant.stiffness)),
          J_m(c.motor_inertia.value_or(plant.motor_inertia)), b_m(c.motor_damping.value_or(plant.motor_damping)),
          gamma_J(a.gamma_J), gamma_b(a.gamma_b), gamma_rho(a.gamma_rho), gamma_beta(a.gamma_beta) {}

    /// [J_hat, b_hat, 1/J_hat, b_hat/J_hat] at t = 0.
    static State initial(double J_hat, double b_hat) {
        State x;
        x << J_hat, b_hat, 1.0 / J_hat, b_hat / J_hat;
        return x;
    }
};

/// Every signal of the backstepping law at one instant.
struct BacksteppingOutput {
    ControlOutput c;    ///< s, tau_d, u and the outer loop's signals (c.rate: [J_hat', b_hat'])
    double z2{0};       ///< tau' - alpha1 [N·m/s]
    double rho_rate{0}, beta_rate{0};
};

namespace detail {

/// alpha1 and the step-1/2 signals, for any scalar type (double or an AutoDiff scalar).
/// v = [q, q', tau, J_hat, b_hat, rho_hat, beta_hat, q_d, q_d', q_d'', q_d'''].
template <typename T>
struct Alpha1 {
    T alpha1, z1, B1, s, tau_d, J_rate, b_rate, q_ddot_r, q_dot_r;
};

template <typename T>
Alpha1<T> alpha1(const Backstepping& c, const T* v) {
    const T &q = v[0], &qd = v[1], &tau = v[2], &J = v[3], &b = v[4], &rho = v[5], &beta = v[6];
    const T &r0 = v[7], &r1 = v[8], &r2 = v[9], &r3 = v[10];
    Alpha1<T> o;
    const T e = q - r0, e_dot = qd - r1;
    o.q_dot_r = r1 - c.lambda * e;
    o.q_ddot_r = r2 - c.lambda * e_dot;
    o.s = qd - o.q_dot_r;
    o.tau_d = J * o.q_ddot_r + b * o.q_dot_r - c.k_s * o.s;
    o.J_rate = -c.gamma_J * o.q_ddot_r * o.s;
    o.b_rate = -c.gamma_b * o.q_dot_r * o.s;
    // tau_d' = A1 + B1 q'': q_r''' = q_d''' + lambda q_d'' - lambda q'', s' = q'' - q_r''.
    const T A1 = o.J_rate * o.q_ddot_r + o.b_rate * o.q_dot_r + J * (r3 + c.lambda * r2) + (b + c.k_s) * o.q_ddot_r;
    o.B1 = -(c.lambda * J + c.k_s);
    o.z1 = tau - o.tau_d;
    o.alpha1 = A1 + o.B1 * (rho * tau - beta * qd) - c.k1 * o.z1 - o.s;
    return o;
}

}  // namespace detail

/// (law, q_d and four derivatives, exact measurement, estimates) => (signals, u, estimate rates).
inline void backstepping_control(const Backstepping& c, const Eigen::Matrix<double, 5, 1>& r, const Measurement& m,
                                 const Backstepping::State& a, BacksteppingOutput& out) {
    // Directions: 0 = d/dq', 1 = d/drho_hat, 2 = d/dbeta_hat, 3 = along every known rate.
    using D = Eigen::AutoDiffScalar<Eigen::Matrix<double, 4, 1>>;
    using V4 = Eigen::Matrix<double, 4, 1>;
    const double tau = c.K * (m.theta - m.q), tau_dot = c.K * (m.theta_dot - m.q_dot);
    const double plain[11] = {m.q, m.q_dot, tau, a[0], a[1], a[2], a[3], r[0], r[1], r[2], r[3]};
    const detail::Alpha1<double> p = detail::alpha1(c, plain);
    // The known rate of each argument (q'' is left to direction 0; the estimates' own rates to 1, 2).
    const double rate[11] = {m.q_dot, 0.0, tau_dot, p.J_rate, p.b_rate, 0.0, 0.0, r[1], r[2], r[3], r[4]};
    D v[11];
    for (int i = 0; i < 11; ++i) {
        V4 d = V4::Zero();
        d[3] = rate[i];
        if (i == 1) d[0] = 1.0;
        if (i == 5) d[1] = 1.0;
        if (i == 6) d[2] = 1.0;
        v[i] = D(plain[i], d);
    }
    const V4 g_alpha = detail::alpha1(c, v).alpha1.derivatives();
    const double z2 = tau_dot - p.alpha1;
    const double c2 = c.K + g_alpha[0];
    const double g = p.z1 * p.B1 + z2 * c2;
    out.rho_rate = -c.gamma_rho * g * tau;
    out.beta_rate = c.gamma_beta * g * m.q_dot;
    const double known = g_alpha[3] + g_alpha[1] * out.rho_rate + g_alpha[2] * out.beta_rate;
    const double q_ddot_hat = a[2] * tau - a[3] * m.q_dot;
    out.z2 = z2;
    ControlOutput& o = out.c;
    o.error = m.q - r[0];
    o.q_dot_r = p.q_dot_r;
    o.q_ddot_r = p.q_ddot_r;
    o.filtered_error = p.s;
    o.desired_torque = p.tau_d;
    o.theta_d = m.q + p.tau_d / c.K;
    o.motor_torque = c.b_m * m.theta_dot + tau + (c.J_m / c.K) * (known + c2 * q_ddot_hat - c.k2 * z2 - p.z1);
    o.rate[0] = p.J_rate;
    o.rate[1] = p.b_rate;
}

}  // namespace flexarm
