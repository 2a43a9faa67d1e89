// The flexible-link plant (plant/flexible_link.hpp) and its closed loop (sim/flexible_link_loop.hpp):
// the energy balance, the modal identities, the trace, the options, the rules, the Quanser scenario
// and the command line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "common.hpp"
#include "flexarm/flexarm.hpp"

using namespace flexarm;

namespace {

using flexarm::test::kPi;
using flexarm::test::quanser_link;

}  // namespace

TEST(FlexibleLink, TheModalMatricesObeyTheBeamIdentities) {
    // M_qe_i = EI phi_i''(0) / omega_i^2 (integrate x rho A phi_i'''' by parts, with the tip conditions).
    PlantParameters p;
    p.tip_mass = 0.02;
    p.tip_inertia = 1e-5;
    p.modes = 6;
    const FlexibleLink m(p);
    for (int i = 0; i < m.r; ++i) EXPECT_NEAR(m.c[i], p.beam_EI * m.modal.phi_root_curv[i] / m.k[i], 1e-10 * std::fabs(m.c[i])) << i;
    EXPECT_NEAR(m.modal.M_qq, p.hub_inertia + p.beam_mass * p.beam_length * p.beam_length / 3 + p.tip_mass * p.beam_length * p.beam_length + p.tip_inertia, 1e-15);
    EXPECT_GT(m.schur, 0.0);
    // Clamped first frequency: beta_1^2 sqrt(EI / (rho A L^4)).
    EXPECT_NEAR(m.modal.omega[0], std::pow(m.modal.beta[0], 2) * m.geometry.frequency_scale(), 1e-12);
}

TEST(FlexibleLink, StoredEnergyChangesByThePowerThatFlowsIn) {
    PlantParameters p;
    p.modes = 4;
    p.modal_damping = 0.02;
    p.tip_mass = 0.01;
    const FlexibleLink m(p);
    using X = Eigen::VectorXd;
    const int nx = m.nx();
    // Augment the state with the integral of the power, integrated by the same RK4.
    X x = X::Zero(nx + 1), next(nx + 1);
    Rk4Data<X> w;
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(nx + 1);
    auto u = [](double t) { return 0.02 * std::sin(7.0 * t) + 0.01 * std::sin(40.0 * t); };
    auto f = [&](int, double t, const X& xs, X& xd) {
        Eigen::VectorXd xp = xs.head(nx), xdp(nx);
        link_derivative(m, xp, u(t), xdp);
        xd.head(nx) = xdp;
        xd[nx] = link_power(m, xp, u(t));
    };
    const double dt = 2e-4;
    for (int k = 0; k < 20000; ++k) {
        rk4_step(f, k * dt, x, dt, w, next);
        x = next;
    }
    const double E = link_energy(m, Eigen::VectorXd(x.head(nx)));
    EXPECT_GT(E, 1e-6);
    EXPECT_NEAR(E, x[nx], 1e-8 * E);
}

TEST(FlexibleLink, ClosedLoopTraceHasTheHubTipAndModalColumns) {
    const Scenario sc = quanser_link();
    const Result res = simulate(sc);
    ASSERT_TRUE(res.summary.ok()) << res.summary.reason;
    const Trace& tr = res.trace;
    EXPECT_EQ(tr.size(), static_cast<std::size_t>(sc.steps() + 1));
    for (const char* c : {"t", "q", "q_ref", "error", "q_dot", "theta", "elastic_torque", "motor_torque", "J_hat", "tip_position",
                          "tip_deflection", "root_curvature", "eta_1", "eta_2", "eta_3", "eta_dot_1", "eta_dot_3"})
        EXPECT_NE(tr.column(c), nullptr) << c;
    EXPECT_EQ(tr.column("eta_4"), nullptr);
    EXPECT_EQ(tr.column("root_strain"), nullptr);  // no thickness given
    const FlexibleLink m(sc.plant);
    const auto &q = *tr.column("q"), &tip = *tr.column("tip_position"), &w = *tr.column("tip_deflection"), &th = *tr.column("theta");
    const auto &u = *tr.column("motor_torque"), &tau = *tr.column("desired_torque"), &kappa = *tr.column("root_curvature");
    const auto &e1 = *tr.column("eta_1"), &e2 = *tr.column("eta_2"), &e3 = *tr.column("eta_3"), &M = *tr.column("elastic_torque");
    double peak_w = 0.0;
    for (std::size_t k = 0; k < tr.size(); ++k) {
        EXPECT_EQ(th[k], q[k]);
        EXPECT_EQ(u[k], tau[k]);  // a rigid drive: the hub torque is the outer loop's
        EXPECT_NEAR(tip[k], sc.plant.beam_length * q[k] + w[k], 1e-15);
        EXPECT_NEAR(w[k], m.modal.phi_tip[0] * e1[k] + m.modal.phi_tip[1] * e2[k] + m.modal.phi_tip[2] * e3[k], 1e-15);
        EXPECT_NEAR(M[k], sc.plant.beam_EI * kappa[k], 1e-15);
        peak_w = std::max(peak_w, std::fabs(w[k]));
    }
    EXPECT_NEAR(res.summary.peak_deflection, peak_w / sc.plant.beam_length, 1e-15);
    EXPECT_GT(peak_w, 1e-4);       // the link does bend
    EXPECT_LT(res.summary.rms_error, 0.01);  // and the hub tracks
    // The estimate of the rigid inertia moves from 4e-3 toward J_h + m L^2/3 = 5.2e-3.
    EXPECT_GT(res.summary.J_hat_final, 4.5e-3);
    EXPECT_LT(res.summary.J_hat_final, 6.0e-3);
}

TEST(FlexibleLink, TheQuanserLinkRingsAtTheMakersThreeHertzWhenTheHubIsHeld) {
    const FlexibleLink m(quanser_link().plant);
    EXPECT_NEAR(m.modal.omega[0] / (2 * kPi), 3.0, 0.003);
    // On its free hub (the servo's inertia) the first mode is higher; the assumed modes bound it from
    // above and agree with the exact hub frequency equation.
    const double beta = beam::roots(m.geometry.on_hub(), 1)[0];
    const double exact = beta * beta * m.geometry.frequency_scale();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.modal.stiffness_matrix(), m.modal.mass_matrix(), Eigen::EigenvaluesOnly);
    const double model = std::sqrt(es.eigenvalues()[1]);
    EXPECT_GT(exact, m.modal.omega[0]);
    EXPECT_GE(model, exact * (1 - 1e-12));
    EXPECT_NEAR(model, exact, 0.01 * exact);
    std::printf("Quanser link: clamped f1 = %.4f Hz, on the hub f1 = %.4f Hz (exact), %.4f Hz (3 modes)\n", m.modal.omega[0] / (2 * kPi),
                exact / (2 * kPi), model / (2 * kPi));
}

TEST(FlexibleLink, SampledControlApproachesContinuousControl) {
    Scenario sc = quanser_link();
    sc.sim.t_final = 3.0;
    const Result cont = simulate(sc);
    double last = 1e9;
    for (double T : {0.004, 0.002, 0.001}) {
        sc.controller.sample_period = T;
        const Result s = simulate(sc);
        ASSERT_TRUE(s.summary.ok());
        double err = 0.0;
        const auto &a = *cont.trace.column("q"), &b = *s.trace.column("q");
        for (std::size_t k = 0; k < a.size(); ++k) err = std::max(err, std::fabs(a[k] - b[k]));
        EXPECT_LT(err, 0.7 * last) << T;
        last = err;
    }
    EXPECT_LT(last, 2e-4);
}

TEST(FlexibleLink, SaturationDelayAndDisturbanceAct) {
    Scenario sc = quanser_link();
    sc.sim.t_final = 2.0;
    sc.actuator.max_torque = 0.01;
    sc.controller.sample_period = 0.002;
    sc.controller.delay_samples = 1;
    sc.disturbance.motor.step = 0.005;
    sc.disturbance.motor.step_time = 1.0;
    sc.validate();
    const Result res = simulate(sc);
    ASSERT_TRUE(res.summary.ok());
    const auto &applied = *res.trace.column("applied_torque"), &u = *res.trace.column("motor_torque"), &d = *res.trace.column("d_hub");
    for (double a : applied) EXPECT_LE(std::fabs(a), 0.01);
    EXPECT_GT(res.summary.saturation_fraction, 0.0);
    const long long m = sc.steps_per_sample();
    for (std::size_t k = static_cast<std::size_t>(2 * m); k + 1 < u.size(); k += static_cast<std::size_t>(m))
        EXPECT_EQ(applied[k], std::min(0.01, std::max(-0.01, u[k - static_cast<std::size_t>(m)])));
    EXPECT_EQ(d.front(), 0.0);
    EXPECT_EQ(d.back(), 0.005);
}

TEST(FlexibleLink, TheStepMustResolveTheHighestSimulatedMode) {
    Scenario sc = quanser_link();
    sc.plant.modes = 6;  // omega_6 of the link on its hub is about 3.4e3 rad/s
    sc.validate();
    try {
        simulate(sc);
        FAIL() << "expected a ValidationError";
    } catch (const ValidationError& e) {
        EXPECT_EQ(e.key(), "sim.dt");
    }
    sc.sim.dt = 5e-5;
    sc.sim.t_final = 0.05;
    EXPECT_TRUE(simulate(sc).summary.ok());
    sc.plant.modes = 0;
    EXPECT_THROW(simulate(sc), ValidationError);
}

TEST(FlexibleLink, AStopRuleEndsTheRun) {
    Scenario sc = quanser_link();
    sc.limits.max_velocity = 0.05;
    sc.validate();
    const Result res = simulate(sc);
    EXPECT_EQ(res.summary.status, "velocity_limit");
    EXPECT_LT(res.trace.size(), static_cast<std::size_t>(sc.steps() + 1));
}

TEST(FlexibleLink, TheSummaryHasTheFirstModeAndTheCompositeIndexOfEverySample) {
    Scenario sc = quanser_link();
    sc.sim.t_final = 2.0;
    sc.link.cost_error = 2.0;
    sc.link.cost_modal = 0.5;
    const Result res = simulate(sc);
    ASSERT_TRUE(res.summary.link.has_value());
    const Summary::Link& f = *res.summary.link;
    // J_c by the trapezoid rule, computed here from the full trace.
    const Trace& tr = res.trace;
    const FlexibleLink m(sc.plant);
    auto trap = [&](auto&& g) {
        double s = 0.0;
        for (std::size_t k = 0; k + 1 < tr.size(); ++k) s += 0.5 * sc.sim.dt * (g(k) + g(k + 1));
        return s;
    };
    const auto &e = *tr.column("error"), &u = *tr.column("motor_torque");
    const double ce = trap([&](std::size_t k) { return 2.0 * e[k] * e[k]; });
    const double cu = trap([&](std::size_t k) { return u[k] * u[k]; });
    double cm = 0.0, cr = 0.0;
    for (int i = 0; i < m.r; ++i) {
        const auto &x = *tr.column("eta_" + std::to_string(i + 1)), &v = *tr.column("eta_dot_" + std::to_string(i + 1));
        cm += trap([&](std::size_t k) { return 0.5 * m.k[i] * x[k] * x[k]; });
        cr += trap([&](std::size_t k) { return v[k] * v[k]; });
    }
    EXPECT_NEAR(f.cost_error, ce, 1e-12 * ce);
    EXPECT_NEAR(f.cost_modal, cm, 1e-10 * cm);
    EXPECT_NEAR(f.cost_modal_rate, cr, 1e-10 * cr);
    EXPECT_NEAR(f.cost_effort, cu, 1e-12 * cu);
    EXPECT_DOUBLE_EQ(f.composite_index, f.cost_error + f.cost_modal + f.cost_modal_rate + f.cost_effort);
    // The first frequency is the hub problem's (4.649 Hz for the Quanser link, docs/flexible_link.md).
    EXPECT_NEAR(f.first_frequency / (2.0 * 3.14159265358979323846), 4.649, 5e-4);
    // A thinned trace leaves the figures as they are.
    sc.sim.record_every = 9;
    const Result thin = simulate(sc);
    EXPECT_NEAR(thin.summary.link->composite_index, f.composite_index, 1e-13 * f.composite_index);
    // A joint run has none.
    EXPECT_FALSE(simulate(Scenario{}).summary.link.has_value());
}

TEST(FlexibleLink, TheShapersLeaveNoResidualVibrationOfTheirMode) {
    const double w = 30.0, z = 0.04, wd = w * std::sqrt(1.0 - z * z);
    for (const char* kind : {"zv", "zvd"}) {
        const InputShaper sh(kind, w, z);
        double sum = 0.0, re = 0.0, im = 0.0, dre = 0.0, dim = 0.0;
        for (int i = 0; i < sh.n; ++i) {
            const double g = sh.A[i] * std::exp(z * w * sh.t[i]);
            sum += sh.A[i];
            re += g * std::cos(wd * sh.t[i]), im += g * std::sin(wd * sh.t[i]);
            dre += sh.t[i] * g * std::cos(wd * sh.t[i]), dim += sh.t[i] * g * std::sin(wd * sh.t[i]);
        }
        EXPECT_NEAR(sum, 1.0, 1e-15) << kind;  // unit gain: the command ends where the reference does
        EXPECT_NEAR(std::hypot(re, im), 0.0, 1e-12) << kind;
        if (std::string(kind) == "zvd") EXPECT_NEAR(std::hypot(dre, dim), 0.0, 1e-12);  // and robust in omega
    }
    EXPECT_FALSE(InputShaper("none", w, z).active());
}

TEST(FlexibleLink, TheCommandLineRunsTheShippedScenario) {
    namespace fs = std::filesystem;
    const fs::path out = fs::temp_directory_path() / ("flexarm_link_" + std::to_string(::getpid()));
    fs::remove_all(out);
    const std::string cmd = std::string(FLEXARM_CLI) + " run " + FLEXARM_SPEC_DIR + "/scenarios/core/quanser_flexible_link.toml --out " +
                            out.string() + " > " + (out.string() + ".log") + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream csv(out / "trace.csv");
    std::string header;
    std::getline(csv, header);
    for (const char* c : {"tip_position", "tip_deflection", "root_curvature", "eta_1", "eta_3", "eta_dot_3"})
        EXPECT_NE(header.find(c), std::string::npos) << c;
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
}
