// The flexible link's notch and reference prefilter (sim/link_filters.hpp, sim/flexible_link_loop.hpp):
// their frequency responses against the closed forms, their realisations integrated by RK4 against those
// responses, the prefilter's step response in a run against its closed form, the effect on a run, and the
// rules.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>

#include "common.hpp"
#include "flexarm/flexarm.hpp"

using namespace flexarm;

namespace {

using flexarm::test::kPi;

/// The Quanser link (spec/scenarios/core/quanser_flexible_link.toml) given a step of 0.3 rad at t = 0 (the hub
/// starts at 0) in place of its sines.
Scenario quanser_step() {
    Scenario sc = flexarm::test::load_core_scenario("quanser_flexible_link");
    sc.reference.amplitudes = {};
    sc.reference.frequencies = {};
    sc.reference.phases = {};
    sc.reference.offset = 0.3;
    sc.sim.dt = 2.5e-4;
    sc.sim.t_final = 3.0;
    sc.validate();
    return sc;
}

/// Steady-state amplitude ratio of y to the input sin(W t) for a filter integrated by RK4 at h: the
/// output's projection on sin and cos over whole periods after 40 time constants.
template <typename Derivative, typename Output>
double rk4_gain(Derivative f, Output g, int nstates, double W, double settle) {
    using X = Eigen::VectorXd;
    const double period = 2.0 * kPi / W, h = period / 400.0;
    Rk4Data<X> w;
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(nstates);
    X x = X::Zero(nstates), next = x;
    const long long n0 = static_cast<long long>(std::ceil(settle / period)) * 400, n1 = n0 + 20 * 400;
    double s = 0.0, c = 0.0;
    for (long long k = 0; k < n1; ++k) {
        const double t = static_cast<double>(k) * h;
        if (k >= n0) {
            const double y = g(x.data(), std::sin(W * t));
            s += y * std::sin(W * t), c += y * std::cos(W * t);
        }
        rk4_step([&](int, double ts, const X& xs, X& xd) { f(xs.data(), std::sin(W * ts), xd.data()); }, t, x, h, w, next);
        x.swap(next);
    }
    return 2.0 * std::hypot(s, c) / static_cast<double>(n1 - n0);
}

}  // namespace

TEST(LinkFilters, TheNotchHasItsClosedFormResponse) {
    for (double zz : {0.0, 0.05, 0.2}) {
        for (double zp : {0.3, 0.5, 0.9}) {
            NotchFilter f;
            f.w = 29.2, f.zeta_z = zz, f.zeta_p = zp;
            EXPECT_NEAR(std::abs(f.response(f.w)), zz / zp, 1e-14);       // gain at the centre
            EXPECT_NEAR(std::abs(f.response(0.0) - 1.0), 0.0, 1e-15);     // DC gain 1
            EXPECT_NEAR(std::abs(f.response(1e7 * f.w)), 1.0, 1e-6);      // and 1 far above
            for (double W : {0.3 * f.w, 0.9 * f.w, 1.7 * f.w, 5.0 * f.w}) {  // the realisation is the rational form
                const std::complex<double> s(0.0, W);
                const std::complex<double> want = (s * s + 2.0 * zz * f.w * s + f.w * f.w) / (s * s + 2.0 * zp * f.w * s + f.w * f.w);
                EXPECT_NEAR(std::abs(f.response(W) - want), 0.0, 1e-14) << W;
            }
        }
    }
    // A full notch is -3 dB at w (sqrt(1 + zeta_p^2) +- zeta_p): a band 2 zeta_p w wide.
    NotchFilter f;
    f.w = 29.2, f.zeta_z = 0.0, f.zeta_p = 0.5;
    for (double sgn : {-1.0, 1.0})
        EXPECT_NEAR(std::abs(f.response(f.w * (std::sqrt(1.0 + 0.25) + sgn * 0.5))), 1.0 / std::sqrt(2.0), 1e-14);
}

TEST(LinkFilters, TheNotchIntegratedByRk4HasThatResponse) {
    NotchFilter f;
    f.w = 29.2, f.zeta_z = 0.02, f.zeta_p = 0.4;
    const double settle = 40.0 / (f.zeta_p * f.w);
    for (double W : {0.25 * f.w, f.w, 2.0 * f.w}) {
        const double g = rk4_gain([&](const double* z, double u, double* zd) { f.derivative(z, u, zd); },
                                  [&](const double* z, double u) { return f.output(z, u); }, 2, W, settle);
        EXPECT_NEAR(g, std::abs(f.response(W)), 1e-6) << W;
    }
}

TEST(LinkFilters, TheButterworthPrefilterHasItsClosedFormResponse) {
    // The normalised polynomials: p + 1; p^2 + sqrt2 p + 1; p^3 + 2p^2 + 2p + 1; p^4 + 2.6131 p^3 + 3.4142 p^2 + 2.6131 p + 1.
    const std::vector<std::vector<double>> want{{1.0}, {1.0, std::sqrt(2.0)}, {1.0, 2.0, 2.0},
                                                {1.0, 2.613125929752753, 3.414213562373095, 2.613125929752753}};
    for (int n = 1; n <= 4; ++n) {
        const std::vector<double> a = butterworth_coefficients(n);
        for (int j = 0; j < n; ++j) EXPECT_NEAR(a[static_cast<std::size_t>(j)], want[static_cast<std::size_t>(n - 1)][static_cast<std::size_t>(j)], 1e-14) << n << " " << j;
        const Prefilter f(n, 12.0);
        EXPECT_NEAR(std::abs(f.response(0.0) - 1.0), 0.0, 1e-15);              // DC gain 1
        EXPECT_NEAR(std::abs(f.response(12.0)), 1.0 / std::sqrt(2.0), 1e-14);  // -3 dB at the cutoff, any order
        for (double W : {3.0, 12.0, 30.0, 120.0})                               // |H|^2 = 1 / (1 + (W / wc)^(2n))
            EXPECT_NEAR(std::abs(f.response(W)), 1.0 / std::sqrt(1.0 + std::pow(W / 12.0, 2 * n)), 1e-13) << n << " " << W;
    }
}

TEST(LinkFilters, ThePrefilterIntegratedByRk4HasThatResponse) {
    for (int n = 1; n <= 4; ++n) {
        const Prefilter f(n, 12.0);
        const double settle = 60.0 / 12.0;
        for (double W : {4.0, 12.0, 36.0}) {
            const double g = rk4_gain([&](const double* x, double r, double* xd) { f.derivative(x, r, xd); },
                                      [&](const double* x, double) { return x[0]; }, n, W, settle);
            EXPECT_NEAR(g, std::abs(f.response(W)), 1e-6) << n << " " << W;
        }
    }
}

TEST(LinkFilters, ARunTracksThePrefilteredStepItsClosedFormGives) {
    // Order 1: q_c = 0.3 (1 - e^(-wc t)); order 2 (zeta = 1/sqrt2):
    // q_c = 0.3 (1 - e^(-zeta wc t) (cos wd t + zeta / sqrt(1 - zeta^2) sin wd t)), wd = wc sqrt(1 - zeta^2).
    for (int n : {1, 2}) {
        Scenario sc = quanser_step();
        sc.link.prefilter_order = n;
        sc.link.prefilter_cutoff = 10.0;
        sc.validate();
        const Result res = simulate(sc);
        ASSERT_TRUE(res.summary.ok());
        const auto &t = *res.trace.column("t"), &qc = *res.trace.column("q_command"), &qr = *res.trace.column("q_ref");
        double worst = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k) {
            const double z = 1.0 / std::sqrt(2.0), wd = 10.0 * z;
            const double want = n == 1 ? 0.3 * (1.0 - std::exp(-10.0 * t[k]))
                                       : 0.3 * (1.0 - std::exp(-z * 10.0 * t[k]) * (std::cos(wd * t[k]) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t[k])));
            worst = std::max(worst, std::fabs(qc[k] - want));
            EXPECT_EQ(qr[k], 0.3);  // the unfiltered reference stays in q_ref
        }
        EXPECT_LT(worst, 1e-9) << n;
    }
}

TEST(LinkFilters, TheNotchAndThePrefilterActOnARun) {
    // The relations docs/flexible_link.md states from these runs (the figures are printed):
    // the notch cuts the step's peak tip deflection but, as it also notches the collocated loop's own damping
    // of the mode, leaves more vibration after the move; a low-pass well below the mode cuts the peak and
    // costs tracking.
    const Scenario base = quanser_step();
    const Result plain = simulate(base);
    Scenario sn = base;
    sn.link.notch = "command";  // centred on the design model's first mode on its hub, zeta_z = 0, zeta_p = 0.5
    sn.validate();
    const Result notched = simulate(sn);
    Scenario sp = base;
    sp.link.prefilter_order = 2;
    sp.link.prefilter_cutoff = 4.0;
    sp.validate();
    const Result low = simulate(sp);
    for (const Result* r : {&plain, &notched, &low}) ASSERT_TRUE(r->summary.ok());
    auto late = [](const Result& r) {  // max |w(L)| over t >= 1.5 s
        const auto &t = *r.trace.column("t"), &w = *r.trace.column("tip_deflection");
        double m = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k)
            if (t[k] >= 1.5) m = std::max(m, std::fabs(w[k]));
        return m;
    };
    const double tip0 = plain.summary.link->peak_tip_deflection, tipn = notched.summary.link->peak_tip_deflection,
                 tipp = low.summary.link->peak_tip_deflection;
    std::printf("peak tip deflection: step %.4g m, notched %.4g m, prefiltered %.4g m; after 1.5 s %.3g, %.3g, %.3g m; "
                "rms error %.4g, %.4g, %.4g rad\n",
                tip0, tipn, tipp, late(plain), late(notched), late(low), plain.summary.rms_error, notched.summary.rms_error,
                low.summary.rms_error);
    EXPECT_LT(tipn, 0.95 * tip0);                    // 18.2 against 20.0 mm
    EXPECT_GT(late(notched), 5.0 * late(plain));     // 4.7e-4 against 1.9e-5 m
    EXPECT_LT(tipp, 0.5 * tip0);                     // 5.5 against 20.0 mm
    EXPECT_GT(low.summary.rms_error, 1.3 * plain.summary.rms_error);  // 0.091 against 0.063 rad
    // applied_torque is the notch of the controller's motor_torque: the filter integrated here on the recorded
    // samples (RK4, the command linear between samples) gives it to the step's O(dt^2).
    const auto &u = *notched.trace.column("motor_torque"), &a = *notched.trace.column("applied_torque");
    NotchFilter f;
    f.w = notched.summary.link->first_frequency;  // the design model is the plant here
    f.zeta_z = 0.0, f.zeta_p = 0.5;
    double z[2] = {0.0, 0.0}, worst = 0.0, scale = 0.0, diff = 0.0;
    const double h = base.sim.dt;
    for (std::size_t k = 0; k < u.size(); ++k) {
        worst = std::max(worst, std::fabs(f.output(z, u[k]) - a[k]));
        scale = std::max(scale, std::fabs(a[k]));
        diff = std::max(diff, std::fabs(u[k] - a[k]));
        if (k + 1 == u.size()) break;
        auto d = [&](const double* zs, double us, double* zd) { f.derivative(zs, us, zd); };
        double k1[2], k2[2], k3[2], k4[2], s[2];
        const double um = 0.5 * (u[k] + u[k + 1]);
        d(z, u[k], k1);
        for (int i = 0; i < 2; ++i) s[i] = z[i] + 0.5 * h * k1[i];
        d(s, um, k2);
        for (int i = 0; i < 2; ++i) s[i] = z[i] + 0.5 * h * k2[i];
        d(s, um, k3);
        for (int i = 0; i < 2; ++i) s[i] = z[i] + h * k3[i];
        d(s, u[k + 1], k4);
        for (int i = 0; i < 2; ++i) z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    EXPECT_GT(diff, 0.1 * scale);       // the notch changes the torque
    EXPECT_LT(worst, 1e-5 * scale) << worst;
    // Sampled control runs the same filters (the held command through the notch): close to the continuous run.
    Scenario ss = sn;
    ss.controller.sample_period = 5e-4;
    ss.validate();
    const Result sampled = simulate(ss);
    ASSERT_TRUE(sampled.summary.ok());
    EXPECT_NEAR(sampled.summary.link->peak_tip_deflection, tipn, 0.05 * tipn);
}

TEST(LinkFilters, TheRulesNameTheirKeys) {
    auto key_of = [](Scenario sc) -> std::string {
        try {
            sc.validate();
            simulate(sc);
        } catch (const ValidationError& e) {
            return e.key();
        }
        return "";
    };
    Scenario sc = quanser_step();
    sc.sim.t_final = 0.01;
    Scenario a = sc;
    a.link.notch = "command", a.link.notch_zero_damping = 0.6, a.link.notch_pole_damping = 0.5;
    EXPECT_EQ(key_of(a), "link.notch_zero_damping");
    Scenario b = sc;
    b.link.prefilter_order = 5, b.link.prefilter_cutoff = 10.0;
    EXPECT_EQ(key_of(b), "link.prefilter_order");
    Scenario c = sc;
    c.link.prefilter_order = 2;
    EXPECT_EQ(key_of(c), "link.prefilter_cutoff");
    Scenario d = sc;
    d.link.prefilter_order = 2, d.link.prefilter_cutoff = 2e3;  // dt = 2.5e-4 s resolves at most 1257 rad/s
    EXPECT_EQ(key_of(d), "link.prefilter_cutoff");
    Scenario e = sc;
    e.link.notch = "command", e.link.notch_frequency = 2e3;
    EXPECT_EQ(key_of(e), "link.notch_frequency");
    Scenario f = sc;
    f.link.notch = "lowpass";
    EXPECT_EQ(key_of(f), "link.notch");
    Scenario g = sc;
    g.link.notch_pole_damping = 0.0;
    EXPECT_EQ(key_of(g), "link.notch_pole_damping");
}

TEST(LinkMeasurement, TipFeedbackWithTheHubLawsGainsDestabilisesTheQuanserLoop) {
    // The hub law's gains on the tip angle q + w(L)/L: the frozen loop (estimates held) has a pole at
    // +6.36 +- 30.6i 1/s (flexarm.link.frozen_loop_matrix; python/tests/test_link_zeros.py checks this
    // run's growth against it). Here: the hub loop settles, the tip loop's vibration grows by orders of magnitude.
    Scenario sc = quanser_step();
    sc.adaptation.gamma_J = 0.0;
    sc.adaptation.gamma_b = 0.0;
    sc.sim.t_final = 2.0;
    sc.validate();
    Scenario st = sc;
    st.link.measurement = "tip";
    st.validate();
    const Result hub = simulate(sc), tip = simulate(st);
    ASSERT_TRUE(hub.summary.ok());
    auto peak = [](const Result& r, double t0, double t1) {
        const auto &t = *r.trace.column("t"), &w = *r.trace.column("tip_deflection");
        double m = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k)
            if (t[k] >= t0 && t[k] < t1) m = std::max(m, std::fabs(w[k]));
        return m;
    };
    const double grow_hub = peak(hub, 1.5, 2.0) / peak(hub, 0.5, 1.0), grow_tip = peak(tip, 1.5, 2.0) / peak(tip, 0.5, 1.0);
    std::printf("tip deflection peak over [1.5, 2) s / over [0.5, 1) s: hub feedback %.3g, tip feedback %.3g (e^(6.36) = %.3g)\n",
                grow_hub, grow_tip, std::exp(6.36));
    EXPECT_LT(grow_hub, 0.1);
    EXPECT_GT(grow_tip, 100.0);
    EXPECT_NEAR(std::log(grow_tip), 6.36, 0.5);
}

namespace {
Scenario payload_run(double t_final) {
    Scenario sc = quanser_step();
    sc.reference.offset = 0.0;
    sc.reference.amplitudes = {0.3, 0.1};  // the scenario's two sines: an exciting reference for q_r''
    sc.reference.frequencies = {1.2, 0.4};
    sc.reference.phases = {};
    sc.sim.dt = 5e-4;
    sc.sim.t_final = t_final;
    sc.plant.tip_mass = 0.03;
    sc.link.payload = "estimate";
    sc.link.gamma_m = 5.0;
    sc.link.payload_min = 0.0;
    sc.link.payload_max = 0.1;
    sc.link.payload_initial = 0.0;
    sc.validate();
    return sc;
}
}  // namespace

TEST(LinkPayload, TheTipMassEstimateConvergesToTheTrueTipMass) {
    // 30 g at the tip, m_hat(0) = 0, gamma_m = 5, 60 s of the two sines: the run ends 0.48 g from it and its mean
    // over the last 20 s is within 1 g (the estimate keeps absorbing the part of the flexible coupling torque
    // the regressor sees: 30.31 g); at 10 s it is still 1.7 g short.
    const Result r = simulate(payload_run(60.0));
    ASSERT_TRUE(r.summary.ok());
    ASSERT_TRUE(r.summary.link && r.summary.link->payload);
    const auto &t = *r.trace.column("t"), &m = *r.trace.column("tip_mass_hat"), &J = *r.trace.column("J_hat");
    double mean = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= 40.0) mean += m[k], ++n;
    mean /= n;
    std::printf("m_hat: final %.5g kg (error %.3g), mean over the last 20 s %.5g kg, at 10 s %.5g kg\n", r.summary.link->tip_mass_hat_final,
                r.summary.link->tip_mass_error, mean, m[20000]);
    EXPECT_NEAR(r.summary.link->tip_mass_hat_final, 0.03, 1e-3);
    EXPECT_NEAR(mean, 0.03, 1e-3);
    EXPECT_NEAR(r.summary.link->tip_mass_error, r.summary.link->tip_mass_hat_final - 0.03, 1e-15);
    EXPECT_EQ(m.front(), 0.0);
    // J_hat = J_0 + L^2 m_hat, J_0 = J_h + rho A L^3 / 3 + J_t
    const PlantParameters& p = payload_run(1.0).plant;
    const double J0 = p.hub_inertia + p.beam_mass * p.beam_length * p.beam_length / 3.0 + p.tip_inertia;
    for (std::size_t k = 0; k < m.size(); k += 997) EXPECT_NEAR(J[k], J0 + p.beam_length * p.beam_length * m[k], 1e-15);
}

TEST(LinkPayload, TheProjectionKeepsTheBounds) {
    // The true 30 g outside [0, 10 g]: the estimate climbs to 10 g and stays there, never above.
    Scenario sc = payload_run(20.0);
    sc.link.payload_max = 0.01;
    sc.validate();
    const Result r = simulate(sc);
    ASSERT_TRUE(r.summary.ok());
    const auto& m = *r.trace.column("tip_mass_hat");
    double hi = -1.0, lo = 1.0;
    for (double v : m) hi = std::max(hi, v), lo = std::min(lo, v);
    EXPECT_LE(hi, 0.01 + 1e-15);
    EXPECT_GE(lo, 0.0);
    EXPECT_NEAR(r.summary.link->tip_mass_hat_final, 0.01, 1e-12);
    // and the start must lie in them
    sc.link.payload_initial = 0.02;
    try {
        simulate(sc);
        FAIL() << "expected a ValidationError";
    } catch (const ValidationError& e) {
        EXPECT_EQ(e.key(), "link.payload_initial");
    }
}
