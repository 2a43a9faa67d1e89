// The n-joint elastic-joint arm in closed loop with the n-joint two-loop adaptive controller
// (lesson §2 and §5 generalised; docs/arm.md):
//   plant       M(q) q'' + C(q, q') q' + g(q) + B_l q' = tau_s + d_l
//               J_m theta'' + B_m theta' + tau_s = u + d_m,    tau_s = K (theta - q) + D (theta' - q')
//   controller  e = q - q_d, q'_r = q_d' - lambda e, q''_r = q_d'' - lambda e', s = q' - q'_r
//               tau_s,d = Y(q, q', q'_r, q''_r) pi_hat + diag(q'_r) b_hat - k_s s,   theta_d = q + K^-1 tau_s,d
//               u = K (theta - q) - K_pm (theta - theta_d) - K_dm (theta' - q'_r)  [+ J_m q''_r + B_m q'_r]
//               a_hat' = Proj(-Gamma Y_a^T s - sigma Gamma (a_hat - a_0)),  Y_a = [Y, diag(q'_r)],  a = [pi, b]
// State X = [q, q', theta, theta', a_hat] (4 n + 11 n). Model (immutable) and Data (workspace).
#pragma once

#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flexarm/actuator/saturation.hpp"
#include "flexarm/core/parameters.hpp"
#include "flexarm/reference.hpp"
#include "flexarm/sensing/sensor.hpp"
#include "flexarm/sim/simulate.hpp"
#include "arm_dynamics.hpp"

namespace flexarm {

/// The loop's model, built once from a scenario with plant.kind = "flexible_joint".
struct ArmLoopModel {
    ArmModel arm;
    int n;   ///< joints
    int na;  ///< estimates, 11 n
    // plant
    Eigen::VectorXd K, D, J_m, B_m, B_l;
    // controller
    double lambda, k_s;
    Eigen::VectorXd k_pm, k_dm;
    bool feedforward;
    Eigen::VectorXd gamma, a_0, a_min, a_max;  ///< [11 n]
    double sigma;
    bool freeze_on_saturation;
    bool consistent{false};  ///< arm.physical_consistency = "pseudo_inertia"
    // loop
    Actuator actuator;
    DisturbanceParameters disturbance;
    bool disturbed;
    Sensor sensor;  ///< [sensing], the same for every joint
    ReferenceParameters reference;
    Eigen::VectorXd ref_offset, ref_scale;
    Limits limits;
    double dt;
    long long steps, record_every, steps_per_sample, delay;
    double sample_period;
    IntegratorSettings integrator;  ///< sim.integrator, sim.rtol, sim.atol
    Eigen::VectorXd initial;  ///< X(0)

    /// Throws ValidationError naming the key for every value that does not fit the URDF.
    explicit ArmLoopModel(const Scenario& sc);
    /// Built from an arm and a scenario whose [arm] lists fit it (tests).
    ArmLoopModel(ArmModel model, const Scenario& sc);
    bool sampled() const { return steps_per_sample > 0; }
    /// Largest elastic frequency sqrt(K_j (1/J_m,j + 1/M_jj(q0))) [rad/s].
    double elastic_frequency() const;
    /// The arm's n elastic modes at q0, ascending [rad/s]: the non-zero roots of det(K_e - w^2 M_e) = 0 with
    /// M_e = diag(M(q0), J_m) and K_e = [[K, -K], [-K, K]] over (q, theta), links and motors free (gravity's
    /// stiffness and the damping left out).
    Eigen::VectorXd elastic_modes() const;
};

/// Every signal of the controller at one instant (per joint unless said).
struct ArmControl {
    Eigen::VectorXd q_d, q_dot_r, q_ddot_r, s, desired_torque, theta_d, u, rate;  ///< rate: [11 n]
    explicit ArmControl(int n);
};

/// The loop's workspace (one per thread).
struct ArmLoopData {
    ArmData dyn;
    ArmControl c;
    Eigen::VectorXd tau_s, link, qdd, u_applied;
    // sensing: what the controller sees, the noise and the velocity filters (per joint q, theta)
    Eigen::VectorXd meas;
    std::mt19937_64 rng;
    std::normal_distribution<double> normal{0.0, 1.0};
    bool sensing_started{false};
    Eigen::VectorXd prev, rate_f;
    explicit ArmLoopData(const ArmLoopModel& L);
};

/// (model, data, X, sampled) => what the controller sees of X: X itself with sensing off, else
/// d.meas with q and theta quantized per joint, and at a controller sample (sampled) their noise
/// (per joint q then theta from one generator) and filtered velocities; the estimates as in X.
const Eigen::VectorXd& arm_measure(const ArmLoopModel& L, ArmLoopData& d, const Eigen::VectorXd& X, bool sampled);

/// (model, data, t, r(t), X) => controller signals in d.c (u commanded, rate projected).
void arm_control(const ArmLoopModel& L, ArmLoopData& d, const ReferenceSample& r, const Eigen::VectorXd& X);

/// (model, data, t, plant state X[4n..], applied u, d(t)) => plant part of X' (first 4 n entries).
void arm_plant_derivative(const ArmLoopModel& L, ArmLoopData& d, double t, const Eigen::VectorXd& X, const Eigen::VectorXd& u,
                          Eigen::VectorXd& Xdot);

/// (model, X) => elastic torques tau_s [n].
Eigen::VectorXd arm_elastic_torque(const ArmLoopModel& L, const Eigen::VectorXd& X);
/// The same into tau [n] (no allocation).
void arm_elastic_torque(const ArmLoopModel& L, const Eigen::VectorXd& X, Eigen::VectorXd& tau);

// Physical consistency of one body's 10 parameters p = [m, h_x, h_y, h_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]
// (h = m c, I about the body frame's origin): the pseudo-inertia
//   P = [[Sigma, h], [h^T, m]],  Sigma = tr(I)/2 1 - I  (= the second moment of the mass distribution)
// is positive definite exactly when the parameters are those of a real body: m > 0 and the inertia
// about the centre of mass positive definite and obeying the triangle inequalities.

/// Relative floor of the projected pseudo-inertia's eigenvalues: lambda_min >= 1e-6 lambda_max.
constexpr double kConsistencyFloor = 1e-6;
/// p[10] => P[4 x 4].
Eigen::Matrix4d pseudo_inertia(const Eigen::Ref<const Eigen::VectorXd>& p);
/// Whether P(p) is positive definite.
bool physically_consistent(const Eigen::Ref<const Eigen::VectorXd>& p);
/// p[10] => the nearest parameters (Euclidean norm of p, the adaptation's metric for one body) whose
/// P has every eigenvalue >= the floor (ADMM; about 40 iterations of a 4 x 4 eigensolve). Returns
/// whether p changed (it is left bit for bit as is when already inside). Allocates nothing.
bool project_physically_consistent(Eigen::Ref<Eigen::VectorXd> p);

/// Stored energy ½ q'ᵀ M q' + U_g(q) + ½ theta'ᵀ J_m theta' + ½ δᵀ K δ, δ = theta - q [J].
double arm_energy(const ArmLoopModel& L, ArmLoopData& d, const Eigen::VectorXd& X);

/// One mode of a linearised loop: natural frequency |s| [rad/s] and damping ratio -Re(s)/|s|.
struct ArmMode {
    double frequency{0.0};
    double damping{1.0};
};

/// The least-damped mode of the loop linearised at X(0) (central differences) with the estimates
/// frozen at a_hat(0) and the reference at t = 0: continuous control (sample_period = 0, the
/// eigenvalues s of A + B F) or the controller sampled every T under a zero-order hold (z of
/// Phi + Gamma F, [Phi Gamma] = the first rows of exp([[A, B], [0, 0]] T), s = log(z) / T).
ArmMode arm_least_damped_mode(const ArmLoopModel& L, double sample_period);

/// Damping ratio below which a sampled run warns of its least-damped mode (as flexarm.analysis
/// calls a frozen loop lightly damped).
constexpr double kArmLightDamping = 0.1;

/// A sampled run's advisory findings: the frozen loop's least-damped mode when its damping ratio is
/// below kArmLightDamping, with its continuous-control value (docs/arm.md).
std::vector<std::pair<std::string, std::string>> arm_warnings(const ArmLoopModel& L);

/// Runs the loop (continuous or sampled, as the scenario says).
Result simulate_arm(const ArmLoopModel& L);

/// arm.urdf as given (absolute, or relative to the working folder), else found in $FLEXARM_URDF_PATH
/// (':'-separated), in data/urdf beside the binary holding this code (the Python package), in the
/// shipped spec/urdf and in example-robot-data's robots folder; else as given.
std::string locate_urdf(const std::string& name);

/// The trace column names of one joint's signals, in order, and of the estimates.
std::vector<std::string> arm_estimate_names(int n);

}  // namespace flexarm
