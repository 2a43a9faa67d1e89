// The only translation unit that includes Pinocchio (its templates take over a minute to compile):
// URDF parsing, ABA, the joint-torque regressor and the reference algorithms of arm_dynamics.hpp.
#include "flexarm/arm/arm_dynamics.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <utility>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "flexarm/core/error.hpp"

namespace flexarm {

struct ArmModelImpl {
    pinocchio::Model model;
    pinocchio::Model weightless;  ///< the same arm without gravity (the regressor's second call)
    std::vector<std::string> names;
};

struct ArmDataImpl {
    pinocchio::Data data;
    Eigen::VectorXd zero, plus, minus;
    explicit ArmDataImpl(const pinocchio::Model& m)
        : data(m), zero(Eigen::VectorXd::Zero(m.nv)), plus(m.nv), minus(m.nv) {}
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

void forward_dynamics(const ArmModel& m, ArmData& d, const VecRef& q, const VecRef& v, const VecRef& tau, Eigen::Ref<Eigen::VectorXd> qdd) {
    qdd = pinocchio::aba(m.impl().model, d.impl().data, q, v, tau);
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

}  // namespace flexarm
