// The flexible link on a hub (lesson §3 and §8): hub angle q and r clamped modes eta (assumed modes,
// plant/beam_modes.hpp), the lesson's linear model with modal damping and a viscous hub:
//   M_qq q'' + M_qe^T eta''                 + b_h q'                 = tau_h + d
//   M_qe q'' + eta''       + D_eta eta'     + K_eta eta              = 0
//   K_eta = diag(omega_i^2), D_eta = diag(2 zeta omega_i), d the disturbance torques.
// plant.drive = rigid: the hub torque tau_h is the drive's u. plant.drive = elastic (the link behind an
// elastic joint): a motor turns the hub through the joint spring,
//   J_m theta'' + b_m theta' + tau_s = u + d_m,   tau_h = tau_s = K (theta - q) + D (theta' - q').
// The link moves in the horizontal plane (no gravity); deflections are small (no centrifugal
// stiffening). State x = [q, eta_1..eta_r, q', eta_1'..eta_r'] (2 (r + 1)), then [theta, theta'] with
// an elastic drive.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../core/error.hpp"
#include "../core/parameters.hpp"
#include "../sim/signals.hpp"
#include "beam_modes.hpp"
#include "flexible_joint_1.hpp"

namespace flexarm {

/// Model of the plant: immutable, built once from validated parameters.
struct FlexibleLink {
    using State = Eigen::VectorXd;

    beam::LinkGeometry geometry;
    beam::ModalModel modal;
    int r;                ///< modes simulated
    double b_h;           ///< hub viscous damping [N·m·s/rad]
    double zeta;          ///< modal damping ratio
    double half_thickness;  ///< distance of the strain gauge from the neutral axis [m]; 0 = no strain output
    Eigen::VectorXd c;    ///< M_qe (r)
    Eigen::VectorXd k;    ///< omega_i^2 (r)
    Eigen::VectorXd d;    ///< 2 zeta omega_i (r)
    double schur;         ///< M_qq - M_qe^T M_qe > 0
    bool elastic;         ///< plant.drive = elastic: motor, joint spring, then the hub
    double K, D, J_m, b_m;  ///< the joint and the motor (elastic drive only) [N·m/rad, N·m·s/rad, kg·m², N·m·s/rad]

    explicit FlexibleLink(const PlantParameters& p)
        : geometry{p.beam_length, p.beam_mass, p.beam_EI, p.tip_mass, p.tip_inertia, p.hub_inertia},
          modal(beam::modal_model(geometry, static_cast<int>(p.modes))), r(static_cast<int>(p.modes)), b_h(p.hub_damping),
          zeta(p.modal_damping), half_thickness(0.5 * p.beam_thickness), c(modal.M_qe), k(modal.omega.array().square()),
          d(2.0 * p.modal_damping * modal.omega.array()), schur(modal.M_qq - modal.M_qe.squaredNorm()), elastic(p.drive == "elastic"),
          K(p.stiffness), D(p.joint_damping), J_m(p.motor_inertia), b_m(p.motor_damping) {}

    int dofs() const { return r + 1 + (elastic ? 1 : 0); }
    int nx() const { return 2 * dofs(); }
    /// Index of theta in the state (elastic drive); theta' follows it.
    int theta_index() const { return 2 * (r + 1); }

    /// The mass matrix of every degree of freedom, [q, eta, theta]: the link's [[M_qq, M_qe^T], [M_qe, I]],
    /// then J_m with an elastic drive.
    Eigen::MatrixXd mass_matrix() const {
        if (!elastic) return modal.mass_matrix();
        Eigen::MatrixXd M = Eigen::MatrixXd::Zero(r + 2, r + 2);
        M.topLeftCorner(r + 1, r + 1) = modal.mass_matrix();
        M(r + 1, r + 1) = J_m;
        return M;
    }
    /// The stiffness matrix: diag(0, omega_i^2), and the joint spring K between q and theta.
    Eigen::MatrixXd stiffness_matrix() const {
        if (!elastic) return modal.stiffness_matrix();
        Eigen::MatrixXd S = Eigen::MatrixXd::Zero(r + 2, r + 2);
        S.topLeftCorner(r + 1, r + 1) = modal.stiffness_matrix();
        S(0, 0) += K, S(r + 1, r + 1) += K, S(0, r + 1) -= K, S(r + 1, 0) -= K;
        return S;
    }
    /// The damping matrix: hub, modes, and the joint's D and the motor's b_m.
    Eigen::MatrixXd damping_matrix() const {
        Eigen::MatrixXd C = Eigen::MatrixXd::Zero(dofs(), dofs());
        C(0, 0) = b_h;
        for (int i = 0; i < r; ++i) C(1 + i, 1 + i) = d[i];
        if (elastic) {
            C(0, 0) += D, C(r + 1, r + 1) += D + b_m, C(0, r + 1) -= D, C(r + 1, 0) -= D;
        }
        return C;
    }
};

/// tau_s = K (theta - q) + D (theta' - q') of an elastic drive [N·m]; 0 for a rigid one.
template <typename X>
double joint_torque(const FlexibleLink& m, const X& x) {
    if (!m.elastic) return 0.0;
    const int n = m.r + 1, th = m.theta_index();
    return m.K * (x[th] - x[0]) + m.D * (x[th + 1] - x[n]);
}

/// (model, x, input) => x'. PlantInput: u the drive's torque (on the hub with a rigid drive, on the
/// motor with an elastic one), d_link on the hub, d_motor on the motor (on the hub with a rigid drive).
/// No allocation.
template <typename X, typename XD>
void link_derivative(const FlexibleLink& m, const X& x, const PlantInput& in, XD& xdot) {
    const int r = m.r, n = r + 1;
    // Forces on [q; eta]: f_q = tau_h - b_h q', f_eta = -D eta' - K eta; then M z'' = f with
    // M = [[M_qq, c^T], [c, I]]: q'' = (f_q - c^T f_eta) / (M_qq - c^T c), eta'' = f_eta - c q''.
    const double tau_s = joint_torque(m, x);
    const double hub = m.elastic ? tau_s + in.d_link : in.u + in.d_link + in.d_motor;
    const double f_q = hub - m.b_h * x[n];
    double cf = 0.0;
    for (int i = 0; i < r; ++i) cf += m.c[i] * (-m.d[i] * x[n + 1 + i] - m.k[i] * x[1 + i]);
    const double q_dd = (f_q - cf) / m.schur;
    xdot[0] = x[n];
    for (int i = 0; i < r; ++i) xdot[1 + i] = x[n + 1 + i];
    xdot[n] = q_dd;
    for (int i = 0; i < r; ++i) xdot[n + 1 + i] = -m.d[i] * x[n + 1 + i] - m.k[i] * x[1 + i] - m.c[i] * q_dd;
    if (m.elastic) {
        const int th = m.theta_index();
        xdot[th] = x[th + 1];
        xdot[th + 1] = (in.u + in.d_motor - m.b_m * x[th + 1] - tau_s) / m.J_m;
    }
}

/// (model, x, hub torque) => x' of a rigid drive (u on the hub, no disturbance).
template <typename X, typename XD>
void link_derivative(const FlexibleLink& m, const X& x, double torque, XD& xdot) {
    link_derivative(m, x, PlantInput{torque, 0.0, 0.0}, xdot);
}

/// What the link's sensors and the trace see at one instant.
struct LinkOutputs {
    double q{0}, q_dot{0};
    double theta{0}, theta_dot{0};  ///< the motor (elastic drive); = q, q' with a rigid drive
    double joint_torque{0};    ///< tau_s of an elastic drive [N·m]; 0 with a rigid one
    double tip_deflection{0};  ///< w(L) [m]
    double tip_position{0};    ///< L q + w(L) [m], the tip's arc position
    double root_curvature{0};  ///< w''(0) [1/m]
    double root_moment{0};     ///< EI w''(0) [N·m], the bending moment the link applies to the hub
    double root_strain{0};     ///< (thickness / 2) w''(0), the surface strain at the root
};

template <typename X>
LinkOutputs link_outputs(const FlexibleLink& m, const X& x) {
    LinkOutputs y;
    const int n = m.r + 1;
    y.q = x[0];
    y.q_dot = x[n];
    y.theta = m.elastic ? x[m.theta_index()] : y.q;
    y.theta_dot = m.elastic ? x[m.theta_index() + 1] : y.q_dot;
    y.joint_torque = joint_torque(m, x);
    for (int i = 0; i < m.r; ++i) {
        y.tip_deflection += m.modal.phi_tip[i] * x[1 + i];
        y.root_curvature += m.modal.phi_root_curv[i] * x[1 + i];
    }
    y.tip_position = m.geometry.length * y.q + y.tip_deflection;
    y.root_moment = m.geometry.EI * y.root_curvature;
    y.root_strain = m.half_thickness * y.root_curvature;
    return y;
}

/// Stored energy: (1/2) z'^T M z' + (1/2) sum omega_i^2 eta_i^2, and with an elastic drive
/// (1/2) J_m theta'^2 + (1/2) K (theta - q)^2 [J].
template <typename X>
double link_energy(const FlexibleLink& m, const X& x) {
    const int n = m.r + 1;
    const double qd = x[n];
    double e = 0.5 * m.modal.M_qq * qd * qd;
    for (int i = 0; i < m.r; ++i) {
        const double ed = x[n + 1 + i];
        e += qd * m.c[i] * ed + 0.5 * ed * ed + 0.5 * m.k[i] * x[1 + i] * x[1 + i];
    }
    if (m.elastic) {
        const int th = m.theta_index();
        const double dq = x[th] - x[0];
        e += 0.5 * m.J_m * x[th + 1] * x[th + 1] + 0.5 * m.K * dq * dq;
    }
    return e;
}

/// dE/dt = u q' - b_h q'^2 - sum 2 zeta omega_i eta_i'^2 (+ the disturbances' power) with a rigid drive;
/// u theta' - b_h q'^2 - b_m theta'^2 - D (theta' - q')^2 - sum 2 zeta omega_i eta_i'^2 (+ d_l q' + d_m theta')
/// with an elastic one [W].
template <typename X>
double link_power(const FlexibleLink& m, const X& x, const PlantInput& in) {
    const int n = m.r + 1;
    double p = -m.b_h * x[n] * x[n];
    for (int i = 0; i < m.r; ++i) p -= m.d[i] * x[n + 1 + i] * x[n + 1 + i];
    if (!m.elastic) return p + (in.u + in.d_link + in.d_motor) * x[n];
    const int th = m.theta_index();
    const double w = x[th + 1], dd = w - x[n];
    return p + (in.u + in.d_motor) * w + in.d_link * x[n] - m.b_m * w * w - m.D * dd * dd;
}

/// link_power with u on the hub of a rigid drive and no disturbance.
template <typename X>
double link_power(const FlexibleLink& m, const X& x, double torque) {
    return link_power(m, x, PlantInput{torque, 0.0, 0.0});
}

/// Energy of modes first..r-1 (0-based), as if each were alone: (1/2)(eta_i'^2 + omega_i^2 eta_i^2) [J].
template <typename X>
double modal_energy(const FlexibleLink& m, const X& x, int first) {
    const int n = m.r + 1;
    double e = 0.0;
    for (int i = first; i < m.r; ++i) e += 0.5 * (x[n + 1 + i] * x[n + 1 + i] + m.k[i] * x[1 + i] * x[1 + i]);
    return e;
}

/// The link's own trace columns (the hub's are the profile's q, q_dot).
struct LinkSignals {
    std::size_t tip_position, tip_deflection, root_curvature, root_strain{static_cast<std::size_t>(-1)};
    std::vector<std::size_t> eta, eta_dot;
    LinkSignals(SignalLayout& l, const FlexibleLink& m)
        : tip_position(l.add("tip_position", "m")), tip_deflection(l.add("tip_deflection", "m")),
          root_curvature(l.add("root_curvature", "1/m")) {
        if (m.half_thickness > 0.0) root_strain = l.add("root_strain", "1");
        for (int i = 0; i < m.r; ++i) eta.push_back(l.add("eta_" + std::to_string(i + 1), "m·kg^0.5"));
        for (int i = 0; i < m.r; ++i) eta_dot.push_back(l.add("eta_dot_" + std::to_string(i + 1), "m·kg^0.5/s"));
    }
    template <typename X>
    void write(const FlexibleLink& m, const X& x, const LinkOutputs& y, double* sig) const {
        sig[tip_position] = y.tip_position;
        sig[tip_deflection] = y.tip_deflection;
        sig[root_curvature] = y.root_curvature;
        if (root_strain != static_cast<std::size_t>(-1)) sig[root_strain] = y.root_strain;
        const int n = m.r + 1;
        for (int i = 0; i < m.r; ++i) {
            sig[eta[static_cast<std::size_t>(i)]] = x[1 + i];
            sig[eta_dot[static_cast<std::size_t>(i)]] = x[n + 1 + i];
        }
    }
};

}  // namespace flexarm
