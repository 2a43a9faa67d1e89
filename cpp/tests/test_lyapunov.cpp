// Lesson §6: with the elastic torque realized exactly (tau_s = tau_s_d), the Lyapunov function
// V = J_l s²/2 + J~²/(2 gamma_J) + b~²/(2 gamma_b) has V' = -(k_s + b_l) s².
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common.hpp"

namespace {

using flexarm::State;

struct Reduced {
    const flexarm::Scenario& sc;
    // Reduced state y = [q, q', J_hat, b_hat]: the link driven by tau_s_d itself.
    std::array<double, 5> derivative(double t, const std::array<double, 5>& y, double* v_dot = nullptr) const {
        const auto r = flexarm::reference<double>(sc.reference, t);
        const State<double> x{y[0], y[1], 0.0, 0.0, y[2], y[3]};
        const auto c = flexarm::controller<double>(sc, r, x);
        const auto& p = sc.plant;
        const double q_ddot = (c.desired_torque - p.link_damping * y[1]) / p.link_inertia;
        if (v_dot) {
            const double s_dot = q_ddot - c.q_ddot_r;  // d/dt q_dot_r = q_ddot_r
            const double Jt = y[2] - p.link_inertia, bt = y[3] - p.link_damping;
            *v_dot = p.link_inertia * c.filtered_error * s_dot + Jt * c.J_hat_rate / sc.adaptation.gamma_J +
                     bt * c.b_hat_rate / sc.adaptation.gamma_b;
        }
        return {y[1], q_ddot, c.J_hat_rate, c.b_hat_rate, (sc.controller.k_s + p.link_damping) * c.filtered_error * c.filtered_error};
    }
    double V(double t, const std::array<double, 5>& y) const {
        const auto r = flexarm::reference<double>(sc.reference, t);
        const auto c = flexarm::controller<double>(sc, r, State<double>{y[0], y[1], 0, 0, y[2], y[3]});
        const auto& p = sc.plant;
        const double Jt = y[2] - p.link_inertia, bt = y[3] - p.link_damping;
        return 0.5 * p.link_inertia * c.filtered_error * c.filtered_error + 0.5 * Jt * Jt / sc.adaptation.gamma_J +
               0.5 * bt * bt / sc.adaptation.gamma_b;
    }
};

TEST(Lyapunov, DerivativeIdentityAtRandomStates) {
    const auto sc = flexarm::test::load_scenario("benchmark");
    const Reduced red{sc};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0), J(0.1, 1.9), b(0.05, 1.9), T(0.0, 12.0);
    for (int i = 0; i < 1000; ++i) {
        const std::array<double, 5> y{u(rng), 2 * u(rng), J(rng), b(rng), 0.0};
        double v_dot = 0;
        const auto d = red.derivative(T(rng), y, &v_dot);
        EXPECT_NEAR(v_dot, -d[4], 1e-12 * (1 + std::fabs(d[4])));
        EXPECT_LE(v_dot, 1e-12);
    }
}

TEST(Lyapunov, DecreaseAlongTrajectoriesEqualsDissipation) {
    const auto sc = flexarm::test::load_scenario("benchmark");
    const Reduced red{sc};
    std::array<double, 5> y{0.2, 0.0, sc.initial.J_hat, sc.initial.b_hat, 0.0};
    const double v0 = red.V(0.0, y), dt = 1e-3;
    auto f = [&](double t, const std::array<double, 5>& z) { return red.derivative(t, z); };
    for (int k = 0; k < 5000; ++k) y = flexarm::rk4_generic(f, k * dt, y, dt);
    const double v1 = red.V(5.0, y);
    EXPECT_LT(v1, v0);
    EXPECT_NEAR(v1 - v0, -y[4], 1e-9 * v0);
}

}  // namespace
