// The n-joint arm linearised about an operating point (docs/analysis.md, "Linear analysis"):
//   plant   X = [q, q', theta, theta'] (4 n), X' = f(X, u, d_l, d_m) as arm_plant_derivative integrates it;
//           A = df/dX from Pinocchio's analytic derivatives of the articulated-body algorithm
//           (d q''/dq, d q''/dq' and M^-1 at the point) chained through the springs and the friction;
//           B = df/d[u, d_l, d_m] (each per joint; d_l a torque on link j, d_m on motor j).
//   controller  u = c(X, q_d) with the estimates frozen (arm_control): F = du/dX and G = du/dq_d,j
//           (q_d,j = reference_offset[j] + ...) by central differences, step kArmLinearStep max(1, |x_i|):
//           Pinocchio gives no derivative of the Slotine–Li regressor's polarised form.
// The frozen closed loop is X' = (A + B_u F) X + B_u G q_d + B_d d; the caller assembles it (and its
// sampled form) from these blocks.
#pragma once

#include <Eigen/Core>

#include "arm_dynamics.hpp"
#include "arm_loop.hpp"

namespace flexarm {

/// Relative step of the central differences of the controller (about the cube root of the machine
/// epsilon: truncation h² and rounding eps/h balance).
constexpr double kArmLinearStep = 6e-6;

/// (model, data, q, q', tau) => d q''/dq, d q''/dq' [n x n] and M^-1 [n x n] of q'' = M^-1 (tau - C q' - g)
/// (pinocchio::computeABADerivatives; M^-1 made symmetric). Allocates (a Pinocchio data of its own).
void forward_dynamics_derivatives(const ArmModel& m, const VecRef& q, const VecRef& v, const VecRef& tau, Eigen::MatrixXd& dqdd_dq,
                                  Eigen::MatrixXd& dqdd_dv, Eigen::MatrixXd& Minv);

/// The blocks of the arm's linearisation at one operating point.
struct ArmLinearisation {
    Eigen::VectorXd X;          ///< the operating point [4 n + 11 n] (plant state, then the frozen estimates)
    Eigen::VectorXd u;          ///< the command there [n]
    Eigen::VectorXi saturated;  ///< per joint: 1 when |u_j| exceeds actuator.max_torque (its F and G rows are 0)
    Eigen::MatrixXd A;          ///< [4n x 4n] plant, analytic
    Eigen::MatrixXd B;          ///< [4n x 3n] over [u_1..u_n, d_l_1..d_l_n, d_m_1..d_m_n]
    Eigen::MatrixXd F;          ///< [n x 4n] du/dX, central differences
    Eigen::MatrixXd G;          ///< [n x n] du/dq_d
    Eigen::MatrixXd A_central;  ///< [4n x 4n] the plant by the same central differences (their accuracy)
};

/// The rest point at q0: q' = theta' = 0, theta = q0 + K^-1 g(q0) (the springs hold the links), the
/// estimates at a_hat(0).
Eigen::VectorXd arm_rest_point(const ArmLoopModel& L, const Eigen::VectorXd& q0);

/// (model, t, X [4 n or 4 n + 11 n]) => the blocks above at X (estimates from X, else a_hat(0)) and
/// the reference at t. Throws std::invalid_argument for an X of the wrong size or not finite.
ArmLinearisation arm_linearize(const ArmLoopModel& L, double t, const Eigen::VectorXd& X);

}  // namespace flexarm
