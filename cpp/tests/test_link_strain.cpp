// Direct strain feedback on the flexible link (link.strain_gain): u += k_eps EI w''(0). With the
// estimates frozen and the reference at rest the loop's energy V = E + k_eps E_beam + (1/2) k_q q^2
// falls by exactly (k_v + b_h) q'^2 when the modes are undamped (docs/flexible_link.md, "Strain feedback"),
// for every k_eps > -1; k_eps > 0 damps the modes in the adaptive run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common.hpp"
#include "flexarm/flexarm.hpp"

using namespace flexarm;

namespace {

using flexarm::test::quanser_link;

/// The Quanser link released from a hub offset, reference at rest, adaptation off, undamped modes.
Scenario released(double k_eps) {
    Scenario sc = quanser_link();
    sc.plant.modal_damping = 0.0;
    sc.adaptation.gamma_J = sc.adaptation.gamma_b = 0.0;
    sc.reference.amplitudes = {0.0, 0.0};
    sc.initial.state = {0.05, 0.0, 0.05, 0.0};
    sc.link.strain_gain = k_eps;
    sc.sim.t_final = 3.0;
    sc.validate();
    return sc;
}

using flexarm::test::col;

}  // namespace

TEST(LinkStrain, TheLoopsEnergyFallsByTheHubDampingForEveryGainAboveMinusOne) {
    for (double k_eps : {-0.6, 0.0, 0.5, 2.0}) {
        const Scenario sc = released(k_eps);
        const Result res = simulate(sc);
        ASSERT_TRUE(res.summary.ok()) << res.summary.reason;
        const FlexibleLink m(sc.plant);
        const Trace& tr = res.trace;
        const double lam = sc.controller.lambda, J = sc.initial.J_hat, b = sc.initial.b_hat;
        const double k_q = lam * (b + sc.controller.k_s), k_v = lam * J + sc.controller.k_s;
        const auto &q = col(tr, "q"), &qd = col(tr, "q_dot");
        std::vector<const flexarm::Column*> eta, etad;
        for (int i = 0; i < m.r; ++i) eta.push_back(&col(tr, "eta_" + std::to_string(i + 1))), etad.push_back(&col(tr, "eta_dot_" + std::to_string(i + 1)));
        // E = (1/2) z'^T M z' + (1/2) eta^T K eta; E_beam = E - (1/2) schur q'^2 = (1/2)|c q' + eta'|^2 + (1/2) eta^T K eta.
        auto V = [&](std::size_t k) {
            double beam = 0.0;
            for (int i = 0; i < m.r; ++i) {
                const double v = m.c[i] * qd[k] + (*etad[i])[k];
                beam += 0.5 * v * v + 0.5 * m.k[i] * (*eta[i])[k] * (*eta[i])[k];
            }
            return 0.5 * m.schur * qd[k] * qd[k] + (1.0 + k_eps) * beam + 0.5 * k_q * q[k] * q[k];
        };
        const double V0 = V(0), dt = sc.sim.dt;
        double dissipated = 0.0, worst = 0.0, rise = 0.0;
        for (std::size_t k = 1; k < tr.size(); ++k) {
            const double p0 = (k_v + sc.plant.hub_damping) * qd[k - 1] * qd[k - 1], p1 = (k_v + sc.plant.hub_damping) * qd[k] * qd[k];
            dissipated += 0.5 * dt * (p0 + p1);
            worst = std::max(worst, std::fabs(V(k) - V0 + dissipated));
            rise = std::max(rise, V(k) - V(k - 1));
        }
        EXPECT_LT(worst, 2e-4 * V0) << "k_eps " << k_eps;  // the trapezoid's O(dt^2) on the fast modes
        EXPECT_LT(rise, 1e-9 * V0) << "k_eps " << k_eps;     // V never rises
        EXPECT_LT(V(tr.size() - 1), 0.5 * V0) << "k_eps " << k_eps;
        if (k_eps != 0.0) {
            const auto& s = col(tr, "strain_feedback");
            const auto& curv = col(tr, "root_curvature");
            for (std::size_t k = 0; k < tr.size(); k += 97) EXPECT_NEAR(s[k], k_eps * sc.plant.beam_EI * curv[k], 1e-15) << k;
        } else {
            EXPECT_EQ(tr.column("strain_feedback"), nullptr);
        }
    }
}

TEST(LinkStrain, PositiveGainDampsTheModesOfTheAdaptiveRun) {
    // The shipped adaptive run: the modal energy after the first second, with and without strain feedback.
    auto modal_energy = [](double k_eps) {
        Scenario sc = quanser_link();
        sc.link.strain_gain = k_eps;
        sc.validate();
        const Result res = simulate(sc);
        EXPECT_TRUE(res.summary.ok()) << res.summary.reason;
        return res.summary.link->cost_modal + res.summary.link->cost_modal_rate;
    };
    const double off = modal_energy(0.0), on = modal_energy(1.0);
    EXPECT_LT(on, 0.8 * off) << "off " << off << " on " << on;
}

TEST(LinkStrain, SampledControlReadsTheGaugeAtTheSample) {
    Scenario sc = quanser_link();
    sc.link.strain_gain = 1.0;
    sc.controller.sample_period = 2e-3;
    sc.validate();
    const Result res = simulate(sc);
    ASSERT_TRUE(res.summary.ok()) << res.summary.reason;
    const auto& s = col(res.trace, "strain_feedback");
    const auto& curv = col(res.trace, "root_curvature");
    const auto& u = col(res.trace, "motor_torque");
    const auto& tau = col(res.trace, "desired_torque");
    const std::size_t per = 4;  // 2e-3 / 5e-4
    for (std::size_t k = 0; k + per < res.trace.size(); k += per) {
        EXPECT_NEAR(s[k], sc.plant.beam_EI * curv[k], 1e-15) << k;
        for (std::size_t j = 1; j < per; ++j) EXPECT_EQ(s[k + j], s[k]) << k + j;  // held between samples
        EXPECT_EQ(u[k], tau[k]);
    }
}

TEST(LinkStrain, TheRulesNameTheKey) {
    Scenario sc = quanser_link();
    sc.link.strain_gain = -1.0;
    flexarm::test::expect_rule(sc, "link.strain_gain", "must be > -1");
    Scenario el = flexarm::test::load_core_scenario("link_on_elastic_joint");
    el.link.strain_gain = 0.5;
    flexarm::test::expect_rule(el, "link.strain_gain");
}
