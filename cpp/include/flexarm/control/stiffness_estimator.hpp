// On-line estimate of the joint stiffness K from the motor side (docs/analysis.md, "Unknown
// stiffness"). The motor equation J_m theta'' + b_m theta' + K delta = u, delta = theta - q, is
// linear in K. Filtered by H(s) = a / (s + a) from rest, both sides stay equal without theta'':
//   y_f = H[u] - J_m H[theta''] - b_m H[theta'] = K H[delta] = K phi,
//   H[theta''] = a (theta' - H[theta']) - a theta'(0) e^(-a t)        (exact, from the filter's ODE).
// The normalised gradient law K_hat' = gamma phi (y_f - K_hat phi) / (1 + phi^2) then gives
// K_tilde' = -gamma phi^2 K_tilde / (1 + phi^2): |K_hat - K| never grows, and it decays to 0 when the
// deflection keeps phi away from 0 on average. The controller uses K_hat where the lesson's law uses
// the known K: in theta_d = q + tau_d / K_hat and in the servo's K_hat delta term.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace flexarm {

struct StiffnessEstimator {
    static constexpr int nx = 4;
    using State = Eigen::Matrix<double, nx, 1>;
    enum Index : int { kKHat = 0, kFilteredTorque = 1, kFilteredVelocity = 2, kFilteredDeflection = 3 };

    double gamma;      ///< adaptation.gamma_K [1/(s·rad²)]
    double a;          ///< adaptation.stiffness_filter [rad/s]
    double J_m, b_m;   ///< the controller's motor model
    double theta_dot_0;  ///< theta'(0) [rad/s]

    /// [K_hat, H[u], H[theta'], H[delta]] at t = 0: the nominal K and filters at rest.
    State initial(double K_nominal) const {
        State x;
        x << K_nominal, 0.0, 0.0, 0.0;
        return x;
    }

    /// (t, estimator state, applied u, theta', delta) => its derivative.
    void derivative(double t, const State& x, double u, double theta_dot, double delta, State& xdot) const {
        const double f_u = x[kFilteredTorque], f_v = x[kFilteredVelocity], phi = x[kFilteredDeflection];
        const double filtered_accel = a * (theta_dot - f_v) - a * theta_dot_0 * std::exp(-a * t);
        const double y = f_u - J_m * filtered_accel - b_m * f_v;
        xdot[kKHat] = gamma * phi * (y - x[kKHat] * phi) / (1.0 + phi * phi);
        xdot[kFilteredTorque] = a * (u - f_u);
        xdot[kFilteredVelocity] = a * (theta_dot - f_v);
        xdot[kFilteredDeflection] = a * (delta - phi);
    }
};

}  // namespace flexarm
