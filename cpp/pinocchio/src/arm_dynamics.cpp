// The only translation unit that includes Pinocchio (its templates take over a minute to compile):
// URDF parsing, ABA, the joint-torque regressor and the reference algorithms of arm_dynamics.hpp.
#include "flexarm/arm/arm_dynamics.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <utility>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "flexarm/arm/arm_linear.hpp"
#include "flexarm/core/error.hpp"

namespace flexarm {

using Motions = PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::Motion);
using Forces = PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::Force);
using BodyRegressor = Eigen::Matrix<double, 6, kBodyParameters>;

struct ArmModelImpl {
    pinocchio::Model model;
    pinocchio::Model weightless;  ///< the same arm without gravity (the regressor's second call)
    std::vector<std::string> names;
    Motions S;  ///< [njoints] each joint's motion subspace in its body frame (constant for 1-DOF joints)
    PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::Inertia::Matrix6) I6;  ///< [njoints] each body's spatial inertia
};

struct ArmDataImpl {
    pinocchio::Data data;
    Eigen::VectorXd zero, plus, minus;
    Motions vp, vm, ap, am, w;  ///< slotine_li_apply's body velocities and accelerations
    Forces F;
    BodyRegressor phi, phi_minus;
    // The joint placements liMi(q) of the last q (shared by the controller and the plant at one state)
    PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::SE3) X;
    Eigen::VectorXd X_q;
    bool X_valid{false};
    // forward_dynamics' articulated-body workspace
    Motions c;
    PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::Inertia::Matrix6) IA;
    PINOCCHIO_ALIGNED_STD_VECTOR(pinocchio::Motion::Vector6) U;
    Eigen::VectorXd u, Dinv;
    explicit ArmDataImpl(const pinocchio::Model& m)
        : data(m), zero(Eigen::VectorXd::Zero(m.nv)), plus(m.nv), minus(m.nv), vp(m.njoints), vm(m.njoints), ap(m.njoints), am(m.njoints),
          w(m.njoints), F(m.njoints), X(m.njoints, pinocchio::SE3::Identity()), X_q(m.nq), c(m.njoints), IA(m.njoints), U(m.njoints),
          u(m.nv), Dinv(m.nv) {}
};

namespace {

pinocchio::Model load(const ArmSource& src) {
    if (!std::ifstream(src.urdf).good()) throw ValidationError("arm.urdf", "cannot read the URDF file '" + src.urdf + "'");
    pinocchio::Model full;
    try {
        pinocchio::urdf::buildModel(src.urdf, full);
    } catch (const std::exception& e) {
        throw ValidationError("arm.urdf", "is not a URDF Pinocchio can build a model from ('" + src.urdf + "'): " + e.what());
    }
    std::vector<pinocchio::JointIndex> locked;
    for (const auto& name : src.locked_joints) {
        if (!full.existJointName(name))
            throw ValidationError("arm.locked_joints", "names no joint of the URDF (got '" + name + "')");
        locked.push_back(full.getJointId(name));
    }
    pinocchio::Model m;
    if (locked.empty()) m = full;
    else pinocchio::buildReducedModel(full, locked, pinocchio::neutral(full), m);
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j)
        if (m.joints[j].nq() != 1 || m.joints[j].nv() != 1)
            throw ValidationError("arm.urdf", "joint '" + m.names[j] + "' is not a 1-DOF revolute or prismatic joint (" +
                                                  m.joints[j].shortname() + "); lock it with arm.locked_joints");
    if (m.nv < 1) throw ValidationError("arm.urdf", "has no movable joint ('" + src.urdf + "')");
    m.gravity.linear() << 0.0, 0.0, -src.gravity;
    m.armature.setZero();  // the motor inertia lives in flexarm's motor-side equation
    return m;
}

}  // namespace

ArmModel::ArmModel(const ArmSource& source) {
    auto impl = std::make_shared<ArmModelImpl>();
    impl->model = load(source);
    impl->weightless = impl->model;
    impl->weightless.gravity.setZero();
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(impl->model.njoints); ++j)
        impl->names.push_back(impl->model.names[j]);
    // S_j: the velocity of body j when joint j alone moves at unit rate. For 1-DOF revolute and
    // prismatic joints (the only kind load() accepts) it is constant in the body frame and the
    // joint's bias acceleration is zero, which slotine_li_apply relies on; checked here at two
    // configurations.
    {
        const auto& model = impl->model;
        pinocchio::Data data(model);
        impl->S.assign(static_cast<std::size_t>(model.njoints), pinocchio::Motion::Zero());
        Eigen::VectorXd q = pinocchio::neutral(model), e = Eigen::VectorXd::Zero(model.nv), a = Eigen::VectorXd::Zero(model.nv);
        for (int pass = 0; pass < 2; ++pass) {
            if (pass == 1) q = Eigen::VectorXd::LinSpaced(model.nq, 0.3, 1.1);  // every joint is 1-DOF: nq = nv
            for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
                const int k = model.joints[j].idx_v();
                e.setZero();
                e[k] = 1.0;
                pinocchio::forwardKinematics(model, data, q, e, a);
                if (pass == 0) impl->S[j] = data.v[j];
                else if (!(data.v[j].toVector() - impl->S[j].toVector()).isZero(1e-12) ||
                         !(data.a[j].toVector() - (data.v[j] ^ impl->S[j]).toVector()).isZero(1e-12))
                    throw ValidationError("arm.urdf", "joint '" + model.names[j] + "' has a motion subspace that depends on its position");
            }
        }
    }
    for (const auto& I : impl->model.inertias) impl->I6.push_back(I.matrix());
    impl_ = std::move(impl);
}

int ArmModel::n() const { return impl_->model.nv; }
const std::vector<std::string>& ArmModel::joint_names() const { return impl_->names; }

Eigen::VectorXd ArmModel::parameters() const {
    const auto& m = impl_->model;
    Eigen::VectorXd pi(kBodyParameters * m.nv);
    for (int j = 1; j < m.njoints; ++j) pi.segment<kBodyParameters>(kBodyParameters * (j - 1)) = m.inertias[j].toDynamicParameters();
    return pi;
}

Eigen::VectorXd ArmModel::urdf_damping() const { return impl_->model.damping; }

ArmData::ArmData(const ArmModel& model) : impl_(std::make_unique<ArmDataImpl>(model.impl().model)) {}
ArmData::~ArmData() = default;
ArmData::ArmData(ArmData&&) noexcept = default;
ArmData& ArmData::operator=(ArmData&&) noexcept = default;

namespace {

/// The joint placements liMi(q) into w.X, computed once per q (the controller and the plant at the
/// same state share them).
void placements(const pinocchio::Model& model, ArmDataImpl& w, const VecRef& q) {
    if (w.X_valid && w.X_q == q) return;
    pinocchio::forwardKinematics(model, w.data, q);
    for (int i = 1; i < model.njoints; ++i) w.X[static_cast<std::size_t>(i)] = w.data.liMi[static_cast<std::size_t>(i)];
    w.X_q = q;
    w.X_valid = true;
}

}  // namespace

void forward_dynamics(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& tau, Eigen::Ref<Eigen::VectorXd> qdd) {
    // The articulated-body algorithm (Featherstone) for 1-DOF joints with constant motion subspaces S
    // and no bias acceleration, in Pinocchio's local convention: gravity as the base's acceleration.
    using pinocchio::Motion;
    const auto& impl = m.impl();
    const auto& model = impl.model;
    auto& w = d.impl();
    placements(model, w, q);
    const int nj = model.njoints;
    w.vp[0].setZero();
    for (int i = 1; i < nj; ++i) {  // velocities, bias accelerations and bias forces
        const std::size_t b = static_cast<std::size_t>(i);
        const int k = model.joints[b].idx_v();
        const Motion jv(impl.S[b].toVector() * v[k]);
        w.vp[b] = w.X[b].actInv(w.vp[model.parents[b]]);
        w.vp[b] += jv;
        w.c[b] = w.vp[b] ^ jv;
        w.IA[b] = impl.I6[b];
        w.F[b] = w.vp[b].cross(model.inertias[b] * w.vp[b]);
    }
    for (int i = nj - 1; i > 0; --i) {  // articulated inertias and forces, to the root
        const std::size_t b = static_cast<std::size_t>(i);
        const int k = model.joints[b].idx_v();
        const auto& S = impl.S[b].toVector();
        w.u[k] = tau[k] - S.dot(w.F[b].toVector());
        w.U[b].noalias() = w.IA[b] * S;
        w.Dinv[k] = 1.0 / S.dot(w.U[b]);
        const auto par = model.parents[b];
        if (par > 0) {
            w.IA[b].noalias() -= w.Dinv[k] * w.U[b] * w.U[b].transpose();
            w.F[b].toVector().noalias() += w.IA[b] * w.c[b].toVector() + w.U[b] * (w.Dinv[k] * w.u[k]);
            w.IA[par] += pinocchio::impl::internal::SE3actOn<double>::run(w.X[b], w.IA[b]);
            w.F[par] += w.X[b].act(w.F[b]);
        }
    }
    w.ap[0] = -model.gravity;
    for (int i = 1; i < nj; ++i) {  // accelerations, from the root
        const std::size_t b = static_cast<std::size_t>(i);
        const int k = model.joints[b].idx_v();
        w.ap[b] = w.X[b].actInv(w.ap[model.parents[b]]);
        w.ap[b] += w.c[b];
        qdd[k] = w.Dinv[k] * (w.u[k] - w.U[b].dot(w.ap[b].toVector()));
        w.ap[b].toVector() += impl.S[b].toVector() * qdd[k];
    }
}

void torque_regressor(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& a, Eigen::Ref<Eigen::MatrixXd> Y) {
    Y = pinocchio::computeJointTorqueRegressor(m.impl().model, d.impl().data, q, v, a);
}

void slotine_li_regressor(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& v_r, const VecRef& a_r,
                          Eigen::Ref<Eigen::MatrixXd> Y) {
    // Y_rnea is linear in (a, gravity) and quadratic in the velocity, Q(u) = C(u) u, whose polar form
    // is C(v) v_r: Q((v + v_r)/2) - Q((v - v_r)/2) = C(v) v_r. So two calls:
    //   Y = Y_rnea(q, (v + v_r)/2, a_r; g) - Y_rnea(q, (v - v_r)/2, 0; no gravity).
    const auto& impl = m.impl();
    auto& w = d.impl();
    w.plus = 0.5 * (v + v_r);
    w.minus = 0.5 * (v - v_r);
    Y = pinocchio::computeJointTorqueRegressor(impl.model, w.data, q, w.plus, a_r);
    Y -= pinocchio::computeJointTorqueRegressor(impl.weightless, w.data, q, w.minus, w.zero);
}

void slotine_li_apply(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& v_r, const VecRef& a_r, const VecRef& p,
                      const VecRef& s, Eigen::Ref<Eigen::VectorXd> tau, Eigen::Ref<Eigen::VectorXd> y) {
    // The polarised form of slotine_li_regressor, body by body: v+ and a+ are the body velocity and
    // acceleration (gravity as a base acceleration) of rates (v + v_r)/2 and accelerations a_r, v-
    // and a- those of (v - v_r)/2 with no acceleration and no gravity; Phi = Phi(v+, a+) - Phi(v-, a-).
    using pinocchio::Force;
    using pinocchio::Motion;
    const auto& impl = m.impl();
    const auto& model = impl.model;
    auto& w = d.impl();
    placements(model, w, q);
    const int nj = model.njoints;
    w.vp[0].setZero();
    w.vm[0].setZero();
    w.ap[0] = -model.gravity;
    w.am[0].setZero();
    w.w[0].setZero();
    for (int i = 1; i < nj; ++i) {
        const auto par = model.parents[static_cast<std::size_t>(i)];
        const pinocchio::SE3& X = w.X[static_cast<std::size_t>(i)];
        const int k = model.joints[static_cast<std::size_t>(i)].idx_v();
        const Motion& S = impl.S[static_cast<std::size_t>(i)];
        const Motion jp(S.toVector() * (0.5 * (v[k] + v_r[k]))), jm(S.toVector() * (0.5 * (v[k] - v_r[k])));
        w.vp[i] = X.actInv(w.vp[par]);
        w.vp[i] += jp;
        w.vm[i] = X.actInv(w.vm[par]);
        w.vm[i] += jm;
        w.ap[i] = X.actInv(w.ap[par]);
        w.ap[i] += w.vp[i] ^ jp;
        w.ap[i].toVector() += S.toVector() * a_r[k];
        w.am[i] = X.actInv(w.am[par]);
        w.am[i] += w.vm[i] ^ jm;
        w.w[i] = X.actInv(w.w[par]);
        w.w[i].toVector() += S.toVector() * s[k];
        w.F[i].setZero();
    }
    for (int i = nj - 1; i > 0; --i) {
        pinocchio::bodyRegressor(w.vp[i], w.ap[i], w.phi);
        pinocchio::bodyRegressor(w.vm[i], w.am[i], w.phi_minus);
        w.phi -= w.phi_minus;
        const auto block = kBodyParameters * (i - 1);
        w.F[i].toVector().noalias() += w.phi * p.segment<kBodyParameters>(block);
        y.segment<kBodyParameters>(block).noalias() = w.phi.transpose() * w.w[i].toVector();
        const int k = model.joints[static_cast<std::size_t>(i)].idx_v();
        tau[k] = impl.S[static_cast<std::size_t>(i)].toVector().dot(w.F[i].toVector());
        const auto par = model.parents[static_cast<std::size_t>(i)];
        if (par > 0) w.F[par] += w.X[static_cast<std::size_t>(i)].act(w.F[i]);
    }
}

Eigen::MatrixXd mass_matrix(const ArmModel& m, ArmData& d, const VecRef& q) {
    Eigen::MatrixXd M = pinocchio::crba(m.impl().model, d.impl().data, q);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    return M;
}

Eigen::MatrixXd coriolis_matrix(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v) {
    return pinocchio::computeCoriolisMatrix(m.impl().model, d.impl().data, q, v);
}

Eigen::VectorXd generalized_gravity(const ArmModel& m, ArmData& d, const VecRef& q) {
    return pinocchio::computeGeneralizedGravity(m.impl().model, d.impl().data, q);
}

Eigen::VectorXd inverse_dynamics(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& a) {
    return pinocchio::rnea(m.impl().model, d.impl().data, q, v, a);
}

double kinetic_energy(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v) {
    return pinocchio::computeKineticEnergy(m.impl().model, d.impl().data, q, v);
}

double potential_energy(const ArmModel& m, ArmData& d, const VecRef& q) {
    return pinocchio::computePotentialEnergy(m.impl().model, d.impl().data, q);
}

void forward_dynamics_derivatives(const ArmModel& m, const VecRef& q, const VecRef& v, const VecRef& tau, Eigen::MatrixXd& dqdd_dq,
                                  Eigen::MatrixXd& dqdd_dv, Eigen::MatrixXd& Minv) {
    const pinocchio::Model& model = m.impl().model;
    pinocchio::Data data(model);
    pinocchio::computeABADerivatives(model, data, q, v, tau);
    dqdd_dq = data.ddq_dq;
    dqdd_dv = data.ddq_dv;
    Minv = data.Minv;
    Minv.triangularView<Eigen::StrictlyLower>() = Minv.transpose();  // Pinocchio fills the upper triangle
}

}  // namespace flexarm
