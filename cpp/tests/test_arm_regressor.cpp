// The Slotine–Li regressor of the n-joint arm: Y(q, q', q'_r, q''_r) a = M q''_r + C(q, q') q'_r + g
// at random states, against Pinocchio's crba, computeCoriolisMatrix and computeGeneralizedGravity,
// and against the hand-derived two-link planar arm; Pinocchio's C against the Christoffel form;
// M' - 2C skew-symmetric with M' by central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "flexarm/arm/arm_dynamics.hpp"
#include "flexarm/core/error.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string show(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string urdf(const std::string& name) { return std::string(FLEXARM_SPEC_DIR) + "/urdf/" + name; }

/// The Panda of example-robot-data with its two finger joints locked (7 joints), or empty.
std::string panda_urdf() {
#ifdef FLEXARM_ROBOTS_DIR
    const std::string p = std::string(FLEXARM_ROBOTS_DIR) + "/panda_description/urdf/panda.urdf";
    if (std::filesystem::exists(p)) return p;
#endif
    return {};
}

flexarm::ArmModel panda() { return flexarm::ArmModel({panda_urdf(), {"panda_finger_joint1", "panda_finger_joint2"}, 9.81}); }

VectorXd random_vector(std::mt19937_64& rng, int n, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = u(rng);
    return x;
}

/// Hand-derived two-link planar arm (docs/arm.md): uniform rods in the vertical plane.
struct TwoLink {
    double m1 = 2.0, m2 = 1.5, l1 = 1.0, lc1 = 0.5, lc2 = 0.4, I1 = 2.0 / 12.0, I2 = 1.5 * 0.64 / 12.0, g0 = 9.81;
    MatrixXd M(const VectorXd& q) const {
        const double c2 = std::cos(q[1]);
        MatrixXd m(2, 2);
        m(0, 0) = m1 * lc1 * lc1 + I1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + I2;
        m(0, 1) = m(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + I2;
        m(1, 1) = m2 * lc2 * lc2 + I2;
        return m;
    }
    MatrixXd C(const VectorXd& q, const VectorXd& v) const {  // Christoffel form
        const double h = -m2 * l1 * lc2 * std::sin(q[1]);
        MatrixXd c(2, 2);
        c << h * v[1], h * (v[0] + v[1]), -h * v[0], 0.0;
        return c;
    }
    VectorXd g(const VectorXd& q) const {
        VectorXd out(2);
        out[0] = (m1 * lc1 + m2 * l1) * g0 * std::cos(q[0]) + m2 * lc2 * g0 * std::cos(q[0] + q[1]);
        out[1] = m2 * lc2 * g0 * std::cos(q[0] + q[1]);
        return out;
    }
};

std::vector<std::pair<std::string, flexarm::ArmModel>> test_arms();

/// max |Y a - (M a_r + C v_r + g)| over random states, with M, C, g from Pinocchio's algorithms.
double worst_regressor_residual(const flexarm::ArmModel& arm, int trials) {
    flexarm::ArmData d(arm);
    const int n = arm.n();
    const VectorXd a = arm.parameters();
    MatrixXd Y(n, flexarm::kBodyParameters * n);
    std::mt19937_64 rng(7);
    double worst = 0.0;
    for (int k = 0; k < trials; ++k) {
        const VectorXd q = random_vector(rng, n, 1.5), v = random_vector(rng, n, 2.0), vr = random_vector(rng, n, 2.0),
                       ar = random_vector(rng, n, 3.0);
        flexarm::slotine_li_regressor(arm, d, q, v, vr, ar, Y);
        const VectorXd want = flexarm::mass_matrix(arm, d, q) * ar + flexarm::coriolis_matrix(arm, d, q, v) * vr +
                              flexarm::generalized_gravity(arm, d, q);
        worst = std::max(worst, (Y * a - want).cwiseAbs().maxCoeff());
    }
    return worst;
}

TEST(ArmRegressor, TwoLinkMatchesPinocchioAlgorithms) {
    const flexarm::ArmModel arm({urdf("two_link_planar.urdf"), {}, 9.81});
    ASSERT_EQ(arm.n(), 2);
    const double worst = worst_regressor_residual(arm, 200);
    RecordProperty("worst", show(worst));
    EXPECT_LE(worst, 1e-10);
}

TEST(ArmRegressor, TwoLinkMatchesHandDerivedEquations) {
    const flexarm::ArmModel arm({urdf("two_link_planar.urdf"), {}, 9.81});
    flexarm::ArmData d(arm);
    const TwoLink hand;
    const VectorXd a = arm.parameters();
    MatrixXd Y(2, 20);
    std::mt19937_64 rng(11);
    double worst_y = 0.0, worst_m = 0.0, worst_c = 0.0, worst_g = 0.0;
    for (int k = 0; k < 200; ++k) {
        const VectorXd q = random_vector(rng, 2, 3.0), v = random_vector(rng, 2, 2.0), vr = random_vector(rng, 2, 2.0),
                       ar = random_vector(rng, 2, 3.0);
        flexarm::slotine_li_regressor(arm, d, q, v, vr, ar, Y);
        const VectorXd want = hand.M(q) * ar + hand.C(q, v) * vr + hand.g(q);
        worst_y = std::max(worst_y, (Y * a - want).cwiseAbs().maxCoeff());
        worst_m = std::max(worst_m, (flexarm::mass_matrix(arm, d, q) - hand.M(q)).cwiseAbs().maxCoeff());
        worst_c = std::max(worst_c, (flexarm::coriolis_matrix(arm, d, q, v) - hand.C(q, v)).cwiseAbs().maxCoeff());
        worst_g = std::max(worst_g, (flexarm::generalized_gravity(arm, d, q) - hand.g(q)).cwiseAbs().maxCoeff());
    }
    RecordProperty("worst", show(worst_y));
    EXPECT_LE(worst_y, 1e-10);
    EXPECT_LE(worst_m, 1e-12);
    EXPECT_LE(worst_c, 1e-12);  // Pinocchio's C is the Christoffel form here
    EXPECT_LE(worst_g, 1e-12);
}

TEST(ArmRegressor, PandaMatchesPinocchioAlgorithms) {
    if (panda_urdf().empty()) GTEST_SKIP() << "example-robot-data's Panda URDF is not installed";
    const auto arm = panda();
    ASSERT_EQ(arm.n(), 7);
    const double worst = worst_regressor_residual(arm, 200);
    RecordProperty("worst", show(worst));
    EXPECT_LE(worst, 1e-10);
}

TEST(ArmRegressor, AppliedWithoutFormingYIsTheMatrixProduct) {
    // slotine_li_apply's O(n) passes give Y p and Y^T s of the matrix regressor, for any parameter
    // vector (not only physical ones: random signs, as adaptation can reach) and any s: on the
    // two-link arm, the 7-joint Panda, and the whole Panda (9 joints: a tree, the hand carrying two
    // prismatic fingers).
    for (const auto& [name, arm] : test_arms()) {
        flexarm::ArmData d(arm);
        const int n = arm.n(), np = flexarm::kBodyParameters * n;
        MatrixXd Y(n, np);
        VectorXd tau(n), y(np);
        std::mt19937_64 rng(13);
        double worst_tau = 0.0, worst_y = 0.0;
        for (int k = 0; k < 200; ++k) {
            const VectorXd q = random_vector(rng, n, 1.5), v = random_vector(rng, n, 2.0), vr = random_vector(rng, n, 2.0),
                           ar = random_vector(rng, n, 3.0), s = random_vector(rng, n, 1.0),
                           p = k == 0 ? arm.parameters() : VectorXd(random_vector(rng, np, 1.0));
            flexarm::slotine_li_regressor(arm, d, q, v, vr, ar, Y);
            flexarm::slotine_li_apply(arm, d, q, v, vr, ar, p, s, tau, y);
            const VectorXd want_tau = Y * p, want_y = Y.transpose() * s;
            worst_tau = std::max(worst_tau, (tau - want_tau).cwiseAbs().maxCoeff() / (1.0 + want_tau.cwiseAbs().maxCoeff()));
            worst_y = std::max(worst_y, (y - want_y).cwiseAbs().maxCoeff() / (1.0 + want_y.cwiseAbs().maxCoeff()));
        }
        RecordProperty(name + " worst", show(std::max(worst_tau, worst_y)));
        EXPECT_LE(worst_tau, 1e-13) << name;
        EXPECT_LE(worst_y, 1e-13) << name;
    }
}

TEST(ArmRegressor, RegressorWithoutReferenceVelocityIsPinocchios) {
    // With q'_r = q' the Slotine–Li regressor is the inverse-dynamics regressor Y_rnea(q, q', q''_r).
    const flexarm::ArmModel arm({urdf("two_link_planar.urdf"), {}, 9.81});
    flexarm::ArmData d(arm);
    std::mt19937_64 rng(3);
    MatrixXd Y(2, 20), Yr(2, 20);
    const VectorXd q = random_vector(rng, 2, 3.0), v = random_vector(rng, 2, 2.0), ar = random_vector(rng, 2, 3.0);
    flexarm::slotine_li_regressor(arm, d, q, v, v, ar, Y);
    flexarm::torque_regressor(arm, d, q, v, ar, Yr);
    EXPECT_LE((Y - Yr).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((Yr * arm.parameters() - flexarm::inverse_dynamics(arm, d, q, v, ar)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ArmRegressor, MassMatrixRateMinusTwoCIsSkew) {
    for (const bool big : {false, true}) {
        if (big && panda_urdf().empty()) continue;
        const flexarm::ArmModel arm = big ? panda() : flexarm::ArmModel({urdf("two_link_planar.urdf"), {}, 9.81});
        flexarm::ArmData d(arm);
        const int n = arm.n();
        std::mt19937_64 rng(5);
        double worst = 0.0;
        for (int k = 0; k < 50; ++k) {
            const VectorXd q = random_vector(rng, n, 1.5), v = random_vector(rng, n, 2.0), x = random_vector(rng, n, 1.0);
            const double h = 1e-6;
            const MatrixXd Mdot = (flexarm::mass_matrix(arm, d, q + h * v) - flexarm::mass_matrix(arm, d, q - h * v)) / (2 * h);
            const MatrixXd N = Mdot - 2.0 * flexarm::coriolis_matrix(arm, d, q, v);
            worst = std::max(worst, std::fabs(x.dot(N * x)) / (1.0 + N.norm()));
            worst = std::max(worst, (N + N.transpose()).cwiseAbs().maxCoeff() / (1.0 + N.norm()));
        }
        EXPECT_LE(worst, 1e-7) << (big ? "panda" : "two-link");
    }
}

/// The two-link arm, and where installed the 7-joint Panda and the whole 9-joint Panda (a tree: the
/// hand carries two prismatic fingers).
std::vector<std::pair<std::string, flexarm::ArmModel>> test_arms() {
    std::vector<std::pair<std::string, flexarm::ArmModel>> arms;
    arms.emplace_back("two-link", flexarm::ArmModel({urdf("two_link_planar.urdf"), {}, 9.81}));
    if (!panda_urdf().empty()) {
        arms.emplace_back("panda", panda());
        arms.emplace_back("panda with fingers", flexarm::ArmModel({panda_urdf(), {}, 9.81}));
    }
    return arms;
}

TEST(ArmRegressor, ForwardDynamicsInvertsRnea) {
    // flexarm's articulated-body pass against Pinocchio's rnea, at random states of each arm.
    for (const auto& [name, arm] : test_arms()) {
        flexarm::ArmData d(arm);
        const int n = arm.n();
        std::mt19937_64 rng(9);
        VectorXd qdd(n);
        double worst = 0.0;
        for (int k = 0; k < 200; ++k) {
            const VectorXd q = random_vector(rng, n, 3.0), v = random_vector(rng, n, 2.0), tau = random_vector(rng, n, 20.0);
            flexarm::forward_dynamics(arm, d, q, v, tau, qdd);
            worst = std::max(worst, (flexarm::inverse_dynamics(arm, d, q, v, qdd) - tau).cwiseAbs().maxCoeff() / (1.0 + tau.cwiseAbs().maxCoeff()));
        }
        RecordProperty(name + " worst", show(worst));
        EXPECT_LE(worst, 1e-12) << name;
    }
}

TEST(ArmRegressor, ControllerAndPlantShareThePlacementsOfOneState) {
    // The joint placements are computed once per q and shared: any order of calls at any states gives
    // bit for bit what a fresh workspace gives (the Pinocchio algorithms in between use their own).
    for (const auto& [name, arm] : test_arms()) {
        flexarm::ArmData shared(arm);
        const int n = arm.n(), np = flexarm::kBodyParameters * n;
        std::mt19937_64 rng(21);
        const VectorXd p = arm.parameters();
        VectorXd qdd(n), qdd_fresh(n), tau(n), tau_fresh(n), y(np), y_fresh(np);
        for (int k = 0; k < 20; ++k) {
            const VectorXd q = random_vector(rng, n, 3.0), v = random_vector(rng, n, 2.0), vr = random_vector(rng, n, 2.0),
                           ar = random_vector(rng, n, 3.0), s = random_vector(rng, n, 1.0), u = random_vector(rng, n, 20.0);
            flexarm::ArmData fresh(arm), fresh2(arm);
            flexarm::slotine_li_apply(arm, fresh, q, v, vr, ar, p, s, tau_fresh, y_fresh);
            flexarm::forward_dynamics(arm, fresh2, q, v, u, qdd_fresh);
            if (k % 2) flexarm::mass_matrix(arm, shared, q + v);  // Pinocchio's own use of the workspace
            flexarm::slotine_li_apply(arm, shared, q, v, vr, ar, p, s, tau, y);
            flexarm::forward_dynamics(arm, shared, q, v, u, qdd);
            EXPECT_TRUE(tau == tau_fresh && y == y_fresh && qdd == qdd_fresh) << name << " at state " << k;
        }
    }
}

TEST(ArmModel, ErrorsNameTheKey) {
    try {
        flexarm::ArmModel({urdf("no_such_file.urdf"), {}, 9.81});
        FAIL();
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "arm.urdf");
    }
    try {
        flexarm::ArmModel({urdf("two_link_planar.urdf"), {"wrist"}, 9.81});
        FAIL();
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "arm.locked_joints");
        EXPECT_NE(e.rule().find("wrist"), std::string::npos);
    }
    if (!panda_urdf().empty()) {
        const flexarm::ArmModel full({panda_urdf(), {}, 9.81});
        EXPECT_EQ(full.n(), 9);  // the fingers are prismatic 1-DOF joints: accepted unless locked
        EXPECT_EQ(panda().joint_names().front(), "panda_joint1");
    }
}

TEST(ArmModel, DataFromTheUrdf) {
    const flexarm::ArmModel arm({urdf("two_link_planar.urdf"), {}, 9.81});
    EXPECT_EQ(arm.joint_names(), (std::vector<std::string>{"shoulder", "elbow"}));
    EXPECT_DOUBLE_EQ(arm.urdf_damping()[0], 0.1);
    EXPECT_DOUBLE_EQ(arm.parameters()[0], 2.0);   // m1
    EXPECT_DOUBLE_EQ(arm.parameters()[10], 1.5);  // m2
}

}  // namespace
