// The arm's linearisation (flexarm/arm/arm_linear.hpp). Does not include Pinocchio: the analytic
// derivatives come from arm_dynamics.cpp.
#include "flexarm/arm/arm_linear.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "flexarm/reference.hpp"

namespace flexarm {

using Eigen::MatrixXd;
using Eigen::VectorXd;

VectorXd arm_rest_point(const ArmLoopModel& L, const VectorXd& q0) {
    const int n = L.n;
    if (q0.size() != n || !q0.allFinite())
        throw std::invalid_argument("q0 must be " + std::to_string(n) + " finite joint angles (one per joint)");
    ArmData d(L.arm);
    const VectorXd g = generalized_gravity(L.arm, d, q0);
    VectorXd X = L.initial;
    X.segment(0, n) = q0;
    X.segment(n, n).setZero();
    X.segment(2 * n, n) = q0 + g.cwiseQuotient(L.K);
    X.segment(3 * n, n).setZero();
    return X;
}

ArmLinearisation arm_linearize(const ArmLoopModel& L, double t, const VectorXd& Xin) {
    const int n = L.n, np = 4 * n;
    if ((Xin.size() != np && Xin.size() != np + L.na) || !Xin.allFinite())
        throw std::invalid_argument("x must be " + std::to_string(np) + " finite numbers [q, q_dot, theta, theta_dot] (or " +
                                    std::to_string(np + L.na) + " with the estimates)");
    ArmLinearisation out;
    out.X = L.initial;
    out.X.head(Xin.size()) = Xin;
    const VectorXd& X = out.X;
    const auto q = X.segment(0, n), v = X.segment(n, n), th = X.segment(2 * n, n), thd = X.segment(3 * n, n);
    ArmLoopData d(L);
    const ReferenceSample r = reference(L.reference, t);

    // the plant: q'' = FD(q, q', tau_s - B_l q' + d_l), tau_s = K (theta - q) + D (theta' - q')
    VectorXd tau(n);
    for (int j = 0; j < n; ++j) tau[j] = L.K[j] * (th[j] - q[j]) + L.D[j] * (thd[j] - v[j]) - L.B_l[j] * v[j];
    MatrixXd dq, dv, Minv;
    forward_dynamics_derivatives(L.arm, q, v, tau, dq, dv, Minv);
    const MatrixXd MK = Minv * L.K.asDiagonal(), MD = Minv * L.D.asDiagonal();
    out.A = MatrixXd::Zero(np, np);
    out.B = MatrixXd::Zero(np, 3 * n);
    out.A.block(0, n, n, n).setIdentity();
    out.A.block(n, 0, n, n) = dq - MK;
    out.A.block(n, n, n, n) = dv - MD - Minv * L.B_l.asDiagonal();
    out.A.block(n, 2 * n, n, n) = MK;
    out.A.block(n, 3 * n, n, n) = MD;
    out.A.block(2 * n, 3 * n, n, n).setIdentity();
    for (int j = 0; j < n; ++j) {
        out.A(3 * n + j, j) = L.K[j] / L.J_m[j];
        out.A(3 * n + j, n + j) = L.D[j] / L.J_m[j];
        out.A(3 * n + j, 2 * n + j) = -L.K[j] / L.J_m[j];
        out.A(3 * n + j, 3 * n + j) = -(L.D[j] + L.B_m[j]) / L.J_m[j];
        out.B(3 * n + j, j) = 1.0 / L.J_m[j];
        out.B(3 * n + j, 2 * n + j) = 1.0 / L.J_m[j];
    }
    out.B.block(n, n, n, n) = Minv;

    // the controller, estimates frozen: central differences of arm_control in X and in q_d,j
    auto command = [&](const ArmLoopModel& M, const VectorXd& x) {
        arm_control(M, d, r, x);
        return VectorXd(d.c.u);
    };
    out.u = command(L, X);
    out.F.resize(n, np);
    out.A_central.resize(np, np);
    VectorXd f_up(np), f_dn(np);
    for (int i = 0; i < np; ++i) {
        const double h = kArmLinearStep * std::max(1.0, std::fabs(X[i]));
        VectorXd up = X, dn = X;
        up[i] += h;
        dn[i] -= h;
        out.F.col(i) = (command(L, up) - command(L, dn)) / (2.0 * h);
        arm_plant_derivative(L, d, t, up, out.u, f_up);
        arm_plant_derivative(L, d, t, dn, out.u, f_dn);
        out.A_central.col(i) = (f_up - f_dn) / (2.0 * h);
    }
    out.G.resize(n, n);
    ArmLoopModel shifted = L;
    for (int j = 0; j < n; ++j) {
        const double h = kArmLinearStep * std::max(1.0, std::fabs(L.ref_offset[j]));
        shifted.ref_offset[j] = L.ref_offset[j] + h;
        const VectorXd up = command(shifted, X);
        shifted.ref_offset[j] = L.ref_offset[j] - h;
        const VectorXd dn = command(shifted, X);
        shifted.ref_offset[j] = L.ref_offset[j];
        out.G.col(j) = (up - dn) / (2.0 * h);
    }
    out.saturated = Eigen::VectorXi::Zero(n);
    for (int j = 0; j < n; ++j)
        if (saturates(L.actuator, out.u[j])) {  // the applied command does not move with the state there
            out.saturated[j] = 1;
            out.F.row(j).setZero();
            out.G.row(j).setZero();
        }
    return out;
}

}  // namespace flexarm
