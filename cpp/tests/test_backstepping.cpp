// controller.inner_loop = "backstepping" (control/backstepping.hpp, docs/analysis.md): checked
// against what its proof says. V = J_l s²/2 + a_tilde' Gamma^-1 a_tilde/2 + z1²/2 + z2²/2 +
// rho_tilde²/(2 gamma_rho) + beta_tilde²/(2 gamma_beta) never grows, and its rate is
// -(k_s + b_l) s² - k1 z1² - k2 z2²; the torque-realisation error eps_tau = z1 goes to 0 where the
// lesson's servo keeps it at a level; rho_hat and beta_hat reach 1/J_l and b_l/J_l.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace {

using flexarm::Result;
using flexarm::Scenario;
using flexarm::test::load_scenario;

using flexarm::test::col;

Scenario backstepping() {
    Scenario sc = load_scenario("benchmark");
    sc.controller.inner_loop = "backstepping";
    sc.validate();
    return sc;
}

TEST(Backstepping, TheLyapunovFunctionNeverGrowsAndItsRateIsTheProofs) {
    const Scenario sc = backstepping();
    const Result r = flexarm::simulate(sc);
    ASSERT_TRUE(r.summary.ok()) << r.summary.reason;
    const auto& p = sc.plant;
    const auto& a = sc.adaptation;
    const auto &s = col(r, "filtered_error"), &tau = col(r, "elastic_torque"), &tau_d = col(r, "desired_torque");
    const auto &z2 = col(r, "z2"), &J = col(r, "J_hat"), &b = col(r, "b_hat"), &rho = col(r, "rho_hat"), &beta = col(r, "beta_hat");
    const std::size_t n = s.size();
    std::vector<double> V(n), Vdot(n);
    for (std::size_t k = 0; k < n; ++k) {
        const double z1 = tau[k] - tau_d[k];
        const double Jt = J[k] - p.link_inertia, bt = b[k] - p.link_damping;
        const double rt = rho[k] - 1.0 / p.link_inertia, btt = beta[k] - p.link_damping / p.link_inertia;
        V[k] = 0.5 * p.link_inertia * s[k] * s[k] + Jt * Jt / (2 * a.gamma_J) + bt * bt / (2 * a.gamma_b) + 0.5 * z1 * z1 +
               0.5 * z2[k] * z2[k] + rt * rt / (2 * a.gamma_rho) + btt * btt / (2 * a.gamma_beta);
        Vdot[k] = -(sc.controller.k_s + p.link_damping) * s[k] * s[k] - sc.controller.k_z1 * z1 * z1 - sc.controller.k_z2 * z2[k] * z2[k];
    }
    for (std::size_t k = 1; k < n; ++k) ASSERT_LE(V[k], V[k - 1] * (1 + 1e-12) + 1e-12) << "V grows at sample " << k;
    // The rate, by the trapezoid rule between samples, once the initial transient has decayed (t > 1 s).
    const double dt = sc.sim.dt;
    double worst = 0.0, scale = 0.0;
    for (std::size_t k = 2000; k + 1 < n; ++k) {
        const double measured = (V[k + 1] - V[k]) / dt, predicted = 0.5 * (Vdot[k] + Vdot[k + 1]);
        worst = std::max(worst, std::fabs(measured - predicted));
        scale = std::max(scale, std::fabs(predicted));
    }
    EXPECT_LT(worst, 1e-5 * scale);
    EXPECT_LT(V.back(), 1e-3 * V.front());
}

/// max |column| over t0 <= t < t1.
double window_max(const Result& r, const char* name, double t0, double t1) {
    const auto& t = col(r, "t");
    const auto& v = col(r, name);
    double m = 0.0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= t0 && t[k] < t1) m = std::max(m, std::fabs(v[k]));
    return m;
}

/// eps_tau = tau_s - tau_d as a column of its own.
Result with_eps_tau(Result r) {
    const auto &tau = col(r, "elastic_torque"), &tau_d = col(r, "desired_torque");
    std::vector<double> eps(tau.size());
    for (std::size_t k = 0; k < tau.size(); ++k) eps[k] = tau[k] - tau_d[k];
    r.trace.names.push_back("eps_tau");
    r.trace.units.push_back("N·m");
    r.trace.data.emplace_back(eps);
    return r;
}

TEST(Backstepping, OverALongRunTheTorqueErrorVanishesAndTheEstimatesReachTheTruth) {
    // 400 s of the benchmark, every 20th sample kept. Measured: the servo's max |eps_tau| stays at
    // 1.3e-2 .. 1.5e-2 N·m in every 20 s window; backstepping's falls 7.3e-4 -> 3.6e-5. The servo's
    // estimates end biased by eps_tau (J_hat 0.368, b_hat 0.065), backstepping's near the truth
    // (0.3496, 0.0749 for 0.35, 0.08); its late tracking error is 0.68x the servo's.
    Scenario sv = load_scenario("benchmark");
    sv.sim.t_final = 400.0;
    sv.sim.record_every = 20;
    sv.validate();
    Scenario bs = backstepping();
    bs.sim.t_final = 400.0;
    bs.sim.record_every = 20;
    bs.validate();
    const Result a = with_eps_tau(flexarm::simulate(sv)), b = with_eps_tau(flexarm::simulate(bs));
    ASSERT_TRUE(a.summary.ok() && b.summary.ok());
    // eps_tau: a level for the servo, -> 0 for backstepping.
    EXPECT_GT(window_max(a, "eps_tau", 380, 400), 0.5 * window_max(a, "eps_tau", 10, 30));
    double prev = window_max(b, "eps_tau", 10, 30);
    for (double w : {50.0, 100.0, 200.0, 300.0, 380.0}) {
        const double m = window_max(b, "eps_tau", w, w + 20);
        EXPECT_LT(m, prev) << "window from " << w;
        prev = m;
    }
    EXPECT_LT(window_max(b, "eps_tau", 380, 400), 0.01 * window_max(a, "eps_tau", 380, 400));
    // The estimates: unbiased with backstepping.
    const auto& p = sv.plant;
    EXPECT_LT(std::fabs(b.summary.J_hat_final - p.link_inertia), 0.1 * std::fabs(a.summary.J_hat_final - p.link_inertia));
    EXPECT_LT(std::fabs(b.summary.b_hat_final - p.link_damping), 0.5 * std::fabs(a.summary.b_hat_final - p.link_damping));
    // Tracking keeps improving, and ends better than the servo's.
    EXPECT_LT(window_max(b, "error", 380, 400), 0.5 * window_max(b, "error", 100, 120));
    EXPECT_LT(window_max(b, "error", 380, 400), 0.8 * window_max(a, "error", 380, 400));
}

TEST(Backstepping, RhoAndBetaReachOneOverJAndBOverJ) {
    const Result bs = flexarm::simulate(backstepping());
    const auto& sc = load_scenario("benchmark").plant;
    EXPECT_NEAR(col(bs, "rho_hat").back(), 1.0 / sc.link_inertia, 1e-3 / sc.link_inertia);
    EXPECT_NEAR(col(bs, "beta_hat").back(), sc.link_damping / sc.link_inertia, 1e-3 * sc.link_damping / sc.link_inertia);
}

TEST(Backstepping, RulesNameTheKey) {
    Scenario sc = backstepping();
    sc.controller.sample_period = 1e-3;
    try {
        sc.validate();
        FAIL() << "accepted backstepping under sampled control";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "controller.inner_loop");
    }
    sc = backstepping();
    sc.adaptation.leakage = 0.1;
    EXPECT_THROW(sc.validate(), flexarm::ValidationError);
    sc = backstepping();
    sc.controller.k_z1 = 0.0;
    try {
        sc.validate();
        FAIL() << "accepted k_z1 = 0";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "controller.k_z1");
    }
}

}  // namespace
