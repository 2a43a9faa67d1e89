// Rigid-link dynamics of an n-joint, fixed-base arm from a URDF, computed by Pinocchio. This header
// does not include Pinocchio: the algorithms are compiled once, in cpp/pinocchio/src/arm_dynamics.cpp.
//   M(q) q'' + C(q, q') q' + g(q) = tau          (link side; flexarm adds friction and the springs)
// Parameters: 10 per body, Pinocchio's order [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz,
// I_zz] with c the centre of mass and I the inertia about the body frame's origin.
// Model (immutable, shared) and Data (one per thread, preallocated) as in Pinocchio.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace flexarm {

constexpr int kBodyParameters = 10;

struct ArmModelImpl;
struct ArmDataImpl;

/// What to build the arm from.
struct ArmSource {
    std::string urdf;                         ///< path of the URDF file
    std::vector<std::string> locked_joints;   ///< joints held at 0 (merged into their parent body)
    double gravity{9.81};                     ///< [m/s²] along -z of the URDF's world
};

/// The arm: kinematic tree and inertial parameters. Every joint is a 1-DOF revolute or prismatic joint.
class ArmModel {
public:
    /// Throws ValidationError("arm.urdf" or "arm.locked_joints", ...) for a file that cannot be used.
    explicit ArmModel(const ArmSource& source);
    int n() const;                                   ///< number of joints
    const std::vector<std::string>& joint_names() const;
    Eigen::VectorXd parameters() const;              ///< [10 n] the URDF's inertial parameters
    Eigen::VectorXd urdf_damping() const;            ///< [n] the URDF's <dynamics damping> [N·m·s/rad]
    const ArmModelImpl& impl() const { return *impl_; }

private:
    std::shared_ptr<const ArmModelImpl> impl_;
};

/// Workspace of one thread.
class ArmData {
public:
    explicit ArmData(const ArmModel& model);
    ~ArmData();
    ArmData(ArmData&&) noexcept;
    ArmData& operator=(ArmData&&) noexcept;
    ArmDataImpl& impl() { return *impl_; }

private:
    std::unique_ptr<ArmDataImpl> impl_;
};

using VecRef = Eigen::Ref<const Eigen::VectorXd>;

/// (model, data, q[n], q'[n], tau[n]) => q''[n] = M^-1 (tau - C q' - g) (articulated-body algorithm).
void forward_dynamics(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& tau, Eigen::Ref<Eigen::VectorXd> qdd);

/// (model, data, q, q', q'_r, q''_r) => Y[n x 10n] with Y a = M q''_r + C(q, q') q'_r + g (Slotine–Li).
/// C is the Christoffel form, symmetric in its two velocity arguments, so (two regressor calls)
///   Y = Y_rnea(q, (q' + q'_r)/2, q''_r) - Y_rnea(q, (q' - q'_r)/2, 0) with gravity off in the second.
/// Allocates nothing.
void slotine_li_regressor(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& v_r, const VecRef& a_r,
                          Eigen::Ref<Eigen::MatrixXd> Y);

/// (model, data, q, q', q'_r, q''_r, p[10 n], s[n]) => tau = Y p [n] and y = Y^T s [10 n], Y the
/// Slotine–Li regressor above, without forming Y: O(n) recursive passes instead of O(n²). One
/// kinematics pass (joint placements) and three body velocities per joint, those of (q' + q'_r)/2,
/// (q' - q'_r)/2 and s, with the accelerations of the polarised form; per body the 6 x 10 body
/// regressor Phi_i = Phi(v+_i, a+_i) - Phi(v-_i, a-_i) gives the body force Phi_i p_i (summed to the
/// root: tau_j = S_j^T F_j) and y_i = Phi_i^T w_i, w_i the body's velocity under joint rates s
/// (the sum over the joints j above i of Y(j, i) s_j is exactly that). Allocates nothing.
void slotine_li_apply(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& v_r, const VecRef& a_r, const VecRef& p,
                      const VecRef& s, Eigen::Ref<Eigen::VectorXd> tau, Eigen::Ref<Eigen::VectorXd> y);

/// (model, data, q, q', q'') => Y_rnea[n x 10n] with Y_rnea a = M q'' + C q' + g (Pinocchio's regressor).
void torque_regressor(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& a, Eigen::Ref<Eigen::MatrixXd> Y);

// Reference quantities (allocate; for tests and checks, not for the step loop).
Eigen::MatrixXd mass_matrix(const ArmModel& m, ArmData& d, const VecRef& q);                    ///< M(q), crba
Eigen::MatrixXd coriolis_matrix(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v);  ///< C(q, q')
Eigen::VectorXd generalized_gravity(const ArmModel& m, ArmData& d, const VecRef& q);            ///< g(q)
Eigen::VectorXd inverse_dynamics(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& a);  ///< rnea
double kinetic_energy(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v);         ///< ½ q'ᵀ M q' [J]
double potential_energy(const ArmModel& m, ArmData& d, const VecRef& q);                         ///< gravity's [J]

}  // namespace flexarm
