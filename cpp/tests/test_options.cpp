// The core-v2 options, each against what its equation says (docs/core.md): leakage, saturation
// with frozen adaptation, sampled control and delay, sensing, the controller's own model, the
// feed-forward inner loop, disturbances and the safety limits; and the controller registry's
// second kind, the composite law (control/composite.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <tuple>

#include "common.hpp"

namespace {

using flexarm::Scenario;
using flexarm::test::load_scenario;

using flexarm::test::col;

template <typename A, typename B>  // trace columns or vectors
double max_diff(const A& a, const B& b) {
    double d = 0;
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) d = std::max(d, std::fabs(a[k] - b[k]));
    return d;
}

Scenario at_rest() {
    Scenario sc;
    sc.reference.amplitudes.clear();
    sc.reference.frequencies.clear();
    return sc;
}

TEST(Leakage, WithZeroErrorTheEstimatesDecayToTheNominalAtSigmaGamma) {
    Scenario sc = at_rest();  // q_d = 0 and the plant at rest: s = 0 for all t
    sc.adaptation.leakage = 0.5;
    sc.adaptation.J_nominal = 0.3;
    sc.adaptation.b_nominal = 0.05;
    sc.initial.J_hat = 1.0;
    sc.sim.t_final = 4.0;
    sc.validate();
    const auto r = flexarm::simulate(sc);
    const auto& t = col(r, "t");
    for (std::size_t k = 0; k < t.size(); k += 500) {
        EXPECT_NEAR(col(r, "J_hat")[k], 0.3 + 0.7 * std::exp(-0.5 * 0.40 * t[k]), 1e-12);
        EXPECT_NEAR(col(r, "b_hat")[k], 0.05 + (0.02 - 0.05) * std::exp(-0.5 * 0.15 * t[k]), 1e-12);
        EXPECT_EQ(col(r, "filtered_error")[k], 0.0);
    }
}

TEST(Leakage, BoundsTheDriftAConstantDisturbanceCauses) {
    // A setpoint under a constant link torque leaves a steady error e; then q_dot_r = -lambda e and
    // b_hat' = gamma_b lambda^2 e^2 > 0 for ever: pure adaptation drifts, leakage settles.
    Scenario sc = load_scenario("setpoint");
    sc.disturbance.link.constant = 0.5;
    sc.sim.t_final = 60.0;
    sc.adaptation.gamma_b = 2.0;
    const auto pure = flexarm::simulate(sc);
    sc.adaptation.leakage = 1.0;
    const auto leak = flexarm::simulate(sc);
    const auto& bp = col(pure, "b_hat");
    const auto& bl = col(leak, "b_hat");
    const std::size_t n = bp.size() - 1, half = n / 2;
    EXPECT_GT(bp[n] - bp[half], 0.05);                    // still climbing in the second half
    EXPECT_LT(std::fabs(bl[n] - bl[half]), 1e-3);         // settled
    EXPECT_LT(bl[n], bp[n]);
}

TEST(Saturation, AnUnreachableLimitGivesTheGoldenRun) {
    const auto golden = flexarm::simulate(load_scenario("benchmark"));
    Scenario sc = load_scenario("benchmark");
    sc.actuator.max_torque = 1e6;
    const auto r = flexarm::simulate(sc);
    for (const char* c : {"q", "theta", "J_hat", "b_hat", "motor_torque"}) EXPECT_EQ(max_diff(col(r, c), col(golden, c)), 0.0) << c;
    EXPECT_EQ(r.summary.saturation_fraction, 0.0);
    for (double u : col(r, "applied_torque")) ASSERT_LE(std::fabs(u), 1e6);
}

TEST(Saturation, TheAppliedTorqueIsClippedAndTheEstimatesFreeze) {
    Scenario sc = load_scenario("benchmark");
    sc.actuator.max_torque = 0.6;
    sc.controller.sample_period = 1e-3;  // sampled: a saturated sample holds the estimates exactly
    const auto r = flexarm::simulate(sc);
    const auto& sat = col(r, "saturated");
    const auto& J = col(r, "J_hat");
    const auto& u = col(r, "applied_torque");
    ASSERT_GT(r.summary.saturation_fraction, 0.01);
    long held = 0;
    for (std::size_t k = 0; k + 2 < sat.size(); k += 2) {  // samples k = 0, 2, 4, ... (T = 2 dt)
        ASSERT_LE(std::fabs(u[k]), 0.6);
        if (sat[k] == 1.0) {
            EXPECT_EQ(J[k + 2], J[k]) << k;
            ++held;
        }
    }
    EXPECT_GT(held, 100);
    sc.adaptation.on_saturation = "continue";
    const auto cont = flexarm::simulate(sc);
    EXPECT_GT(max_diff(col(cont, "J_hat"), J), 1e-3);  // adapting through saturation changes the estimates
}

TEST(Sampled, ConvergesToContinuousControlAsThePeriodShrinks) {
    Scenario sc = load_scenario("benchmark");
    sc.sim.t_final = 4.0;
    sc.sim.dt = 1e-4;
    const auto cont = flexarm::simulate(sc);
    std::vector<double> d;
    for (double T : {1.6e-3, 8e-4, 4e-4, 2e-4, 1e-4}) {
        sc.controller.sample_period = T;
        d.push_back(max_diff(col(flexarm::simulate(sc), "q"), col(cont, "q")));
    }
    for (std::size_t i = 1; i < d.size(); ++i) {
        EXPECT_LT(d[i], d[i - 1]);
        EXPECT_NEAR(d[i - 1] / d[i], 2.0, 0.5) << i;  // zero-order hold: first order in T
    }
}

TEST(Sampled, ADelayShiftsTheAppliedCommandByWholeSamples) {
    Scenario sc = load_scenario("benchmark");
    sc.sim.t_final = 2.0;
    sc.controller.sample_period = 2e-3;  // m = 4 plant steps
    sc.controller.delay_samples = 3;
    const auto r = flexarm::simulate(sc);
    const auto& cmd = col(r, "motor_torque");
    const auto& applied = col(r, "applied_torque");
    for (std::size_t k = 0; k < 12; ++k) EXPECT_EQ(applied[k], 0.0);
    for (std::size_t k = 12; k < cmd.size(); ++k) ASSERT_EQ(applied[k], cmd[k - 12]) << k;
    // The delay costs tracking: a phase lag of omega T d on the loop.
    sc.controller.delay_samples = 0;
    EXPECT_GT(r.summary.rms_error, flexarm::simulate(sc).summary.rms_error);
}

TEST(Sampled, APeriodTooSlowForTheElasticModeIsFlagged) {
    Scenario sc;
    sc.controller.sample_period = 5e-4;
    EXPECT_TRUE(flexarm::warnings(sc).empty());
    sc.controller.sample_period = 0.025;  // 2 pi / omega_e = 0.208 s: fewer than 10 samples a period
    sc.validate();
    const auto w = flexarm::warnings(sc);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0].first, "controller.sample_period");
}

TEST(Sensing, QuantizationErrorIsAtMostHalfACount) {
    Scenario sc = load_scenario("benchmark");
    sc.sensing.link_counts = 2000;
    sc.sensing.motor_counts = 500;
    const auto r = flexarm::simulate(sc);
    const double dl = 2 * M_PI / 2000, dm = 2 * M_PI / 500;
    double worst_l = 0, worst_m = 0;
    for (std::size_t k = 0; k < r.trace.size(); ++k) {
        worst_l = std::max(worst_l, std::fabs(col(r, "q_measured")[k] - col(r, "q")[k]));
        worst_m = std::max(worst_m, std::fabs(col(r, "theta_measured")[k] - col(r, "theta")[k]));
    }
    EXPECT_LE(worst_l, dl / 2 * (1 + 1e-12));
    EXPECT_LE(worst_m, dm / 2 * (1 + 1e-12));
    EXPECT_GT(worst_m, dm / 4);  // the quantizer really acts
}

TEST(Sensing, NoiseIsReproducibleFromItsSeed) {
    Scenario sc = load_scenario("benchmark");
    sc.sim.t_final = 2.0;
    sc.controller.sample_period = 1e-3;
    sc.sensing.link_noise = 1e-3;
    const auto a = flexarm::simulate(sc), b = flexarm::simulate(sc);
    EXPECT_EQ(max_diff(col(a, "q"), col(b, "q")), 0.0);
    sc.sensing.seed = 2;
    EXPECT_GT(max_diff(col(flexarm::simulate(sc), "q"), col(a, "q")), 1e-6);
}

TEST(Sensing, ExactStateIsRecoveredAsResolutionAndCutoffGrow) {
    // Filtered-difference velocities from quantized positions approach the exact-state sampled run
    // as counts -> infinity, cutoff -> infinity and the sample period -> 0 together.
    std::vector<double> d;
    for (int i = 0; i < 4; ++i) {
        Scenario sc = load_scenario("benchmark");
        sc.sim.t_final = 2.0;
        sc.sim.dt = 4e-4 / (1 << i);
        sc.controller.sample_period = sc.sim.dt;
        const auto exact = flexarm::simulate(sc);
        sc.sensing.link_counts = sc.sensing.motor_counts = 1LL << (16 + 3 * i);
        sc.sensing.velocity = "filtered_difference";
        sc.sensing.velocity_cutoff = 2000.0 * (1 << (2 * i));
        d.push_back(max_diff(col(flexarm::simulate(sc), "q"), col(exact, "q")));
    }
    for (std::size_t i = 1; i < d.size(); ++i) EXPECT_LT(d[i], 0.7 * d[i - 1]) << i;
    EXPECT_LT(d.back(), 1e-4);
}

TEST(ControllerModel, PlantDefaultIsTheGoldenAndAWrongStiffnessChangesTheRun) {
    Scenario sc = load_scenario("benchmark");
    const auto golden = flexarm::simulate(sc);
    sc.controller.stiffness = 40.0;  // the true value, given explicitly
    EXPECT_EQ(max_diff(col(flexarm::simulate(sc), "q"), col(golden, "q")), 0.0);
    sc.controller.stiffness = 30.0;
    const auto wrong = flexarm::simulate(sc);
    EXPECT_GT(max_diff(col(wrong, "q"), col(golden, "q")), 1e-4);
}

TEST(InnerLoop, FeedforwardAddsTheModelsMotorTorque) {
    const Scenario sc;
    flexarm::ControllerParameters ff = sc.controller;
    ff.inner_loop = "servo_feedforward";
    const flexarm::TwoLoopAdaptive plain(sc.controller, sc.adaptation, sc.plant), fwd(ff, sc.adaptation, sc.plant);
    const flexarm::ReferenceSample r{0.3, 0.5, -0.7};
    const flexarm::Measurement m{0.25, 0.4, 0.27, 0.45};
    flexarm::TwoLoopAdaptive::State a;
    a << 0.3, 0.05;
    flexarm::ControlOutput o1, o2;
    flexarm::control(plain, r, m, a, o1);
    flexarm::control(fwd, r, m, a, o2);
    EXPECT_NEAR(o2.motor_torque - o1.motor_torque, 0.05 * o1.q_ddot_r + 0.03 * o1.q_dot_r, 1e-15);
    EXPECT_EQ(o2.desired_torque, o1.desired_torque);
}

TEST(Limits, TorqueAndVelocityLimitsStopTheRunAndKeepTheTrace) {
    Scenario sc = load_scenario("benchmark");
    sc.limits.max_elastic_torque = 0.3;
    auto r = flexarm::simulate(sc);
    EXPECT_EQ(r.summary.status, "elastic_torque_limit");
    for (double v : col(r, "elastic_torque")) ASSERT_LE(std::fabs(v), 0.3);
    EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(r.summary.steps + 1));
    sc = load_scenario("benchmark");
    sc.limits.max_velocity = 0.5;
    r = flexarm::simulate(sc);
    EXPECT_EQ(r.summary.status, "velocity_limit");
    EXPECT_NEAR(r.summary.stop_time, col(r, "t").back() + sc.sim.dt, 1e-12);
}

TEST(Validation, CoreOptionRulesNameTheirKey) {
    auto expect_key = [](Scenario sc, const char* key) {
        try {
            sc.validate();
            ADD_FAILURE() << key << " accepted";
        } catch (const flexarm::ValidationError& e) {
            EXPECT_EQ(e.key(), key) << e.what();
        }
    };
    Scenario sc;
    sc.controller.sample_period = 7e-4;  // not a multiple of dt
    expect_key(sc, "controller.sample_period");
    sc = Scenario{};
    sc.controller.delay_samples = 1;
    expect_key(sc, "controller.delay_samples");
    sc = Scenario{};
    sc.sensing.velocity = "filtered_difference";
    expect_key(sc, "sensing.velocity");
    sc = Scenario{};
    sc.controller.inner_loop = "pid";
    expect_key(sc, "controller.inner_loop");
    sc = Scenario{};
    sc.controller.stiffness = -1.0;
    expect_key(sc, "controller.stiffness");
    sc = Scenario{};
    sc.sim.t_final = 6000.0;  // 12e6 samples: more trace than is kept in memory
    expect_key(sc, "sim.t_final");
}

}  // namespace

namespace {

TEST(StepStability, AStiffServoLeavesTheRk4RegionAtAnAcceptedStep) {
    flexarm::Scenario sc;
    sc.controller.k_pm = 2000.0;
    sc.controller.k_dm = 60.0;
    sc.sim.t_final = 1.0;
    const auto eig = flexarm::linearised_eigenvalues(flexarm::LoopModel(sc));
    double fastest = 0;
    for (int i = 0; i < 4; ++i) fastest = std::max(fastest, std::abs(eig[i]));
    EXPECT_NEAR(fastest, 1166.8, 1.0);  // the motor servo's pole
    const double h = flexarm::largest_stable_step(eig);
    EXPECT_NEAR(h, 2.785293563405 / fastest, 2e-6);  // RK4's real-axis limit over |lambda| (a real pole)
    sc.sim.dt = 2e-3;
    sc.validate();
    auto ok = flexarm::simulate(sc);
    EXPECT_TRUE(ok.warnings.empty());
    EXPECT_LT(ok.summary.rms_error, 0.1);
    sc.sim.dt = 2.5e-3;
    sc.sim.t_final = 1.0;
    sc.validate();  // the elastic-mode rule accepts it (dt <= 1.04e-2)
    const auto bad = flexarm::simulate(sc);
    ASSERT_EQ(bad.warnings.size(), 1u);
    EXPECT_EQ(bad.warnings[0].first, "sim.dt");
    EXPECT_GT(bad.summary.max_abs_error, 1.0);  // and indeed the run blows up
}

TEST(StepStability, TheBenchmarkIsWellInside) {
    const flexarm::Scenario sc;
    EXPECT_GT(flexarm::largest_stable_step(flexarm::linearised_eigenvalues(flexarm::LoopModel(sc))), 0.05);
    EXPECT_TRUE(flexarm::simulate(sc).warnings.empty());
}

}  // namespace

// controller.kind = "composite" (control/composite.hpp, docs/composite.md): the registry's second kind.
namespace {

using CompositeLoopLaw = flexarm::CompositeLaw<flexarm::LoopModel>;

Scenario composite(double K = 40.0, double k_v = 2.0) {
    Scenario sc;
    sc.controller.kind = "composite";
    sc.plant.stiffness = K;
    sc.controller.k_v = k_v;
    return sc;
}

Eigen::Vector4cd composite_eigenvalues(const Scenario& sc) { return flexarm::linearised_eigenvalues<CompositeLoopLaw>(flexarm::LoopModel(sc)); }

/// The eigenvalue of the elastic mode: the largest imaginary part.
std::complex<double> elastic_eigenvalue(const Eigen::Vector4cd& e) {
    int j = 0;
    for (int i = 1; i < 4; ++i)
        if (e[i].imag() > e[j].imag()) j = i;
    return e[j];
}

/// d of z'' + d z' + omega_e^2 z as K grows (control/composite.hpp), at the initial J_hat.
double fast_damping(const Scenario& sc) {
    const auto& p = sc.plant;
    const double J = p.link_inertia + p.motor_inertia;
    return sc.controller.k_v / p.motor_inertia - (sc.controller.k_s + sc.initial.J_hat * sc.controller.lambda) / J +
           p.motor_damping * p.link_inertia / (p.motor_inertia * J) + p.link_damping * p.motor_inertia / (p.link_inertia * J);
}

TEST(Composite, TheFastDampingAddsKvOverJmToTheLinearisedLoop) {
    // Exactly: u gains -k_v (theta' - q'), so the trace of the frozen loop's A gains -k_v / J_m at any K.
    const double J_m = Scenario{}.plant.motor_inertia;
    const auto e0 = composite_eigenvalues(composite(40.0, 0.0)), e2 = composite_eigenvalues(composite(40.0, 2.0));
    EXPECT_NEAR((e2.sum() - e0.sum()).real(), -2.0 / J_m, 1e-6 * 2.0 / J_m);
    // As K grows the elastic pair's real part tends to -d/2, the fast subsystem's closed form; the
    // error falls like 1/K (the slow and fast time scales part as omega_e grows like sqrt(K)).
    double last = 0.0;
    for (double K : {4e3, 4e4, 4e5}) {
        for (double k_v : {0.0, 2.0}) {
            const Scenario sc = composite(K, k_v);
            const double err = std::fabs(elastic_eigenvalue(composite_eigenvalues(sc)).real() + 0.5 * fast_damping(sc));
            if (k_v == 2.0) {
                if (last > 0.0) EXPECT_LT(err, 0.2 * last) << "K = " << K;
                last = err;
            }
            EXPECT_LT(err, 120.0 / K) << "K = " << K << ", k_v = " << k_v;  // measured: 35/K (k_v = 0), 104/K (k_v = 2)
        }
    }
}

TEST(Composite, WithoutFastDampingTheElasticModeIsUnstableAtEveryStiffness) {
    // The slow law feeds the link velocity back at the motor: -(k_s + J_hat lambda) / J of damping.
    for (double K : {40.0, 4e3, 4e5}) EXPECT_GT(elastic_eigenvalue(composite_eigenvalues(composite(K, 0.0))).real(), 6.0) << "K = " << K;
    // k_v,min of control/composite.hpp is the boundary, as K grows.
    Scenario sc = composite(4e5);
    const flexarm::Composite c(sc.controller, sc.adaptation);
    const auto& p = sc.plant;
    const double k_min = flexarm::composite_kv_min(c, sc.initial.J_hat, p.link_inertia, p.link_damping, p.motor_inertia, p.motor_damping, 0.0);
    EXPECT_NEAR(k_min, 0.6648, 1e-4);
    sc.controller.k_v = 1.01 * k_min;
    EXPECT_LT(elastic_eigenvalue(composite_eigenvalues(sc)).real(), 0.0);
    sc.controller.k_v = 0.99 * k_min;
    EXPECT_GT(elastic_eigenvalue(composite_eigenvalues(sc)).real(), 0.0);
    // The run says so: k_v = 0 warns and oscillates away; the default k_v does not warn.
    Scenario bad = composite(40.0, 0.0);
    bad.validate();
    const auto r = flexarm::simulate(bad);
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_EQ(r.warnings.back().first, "controller.k_v");
    EXPECT_NE(r.summary.status, "ok");
    Scenario good = composite();
    good.validate();
    EXPECT_TRUE(flexarm::simulate(good).warnings.empty());
}

/// The rigid model (J_l + J_m) q'' + (b_l + b_m) q' = u under the slow law alone, RK4 at the run's dt.
std::vector<double> rigid_run(const Scenario& sc) {
    const flexarm::Composite c(sc.controller, sc.adaptation);
    const double J = sc.plant.link_inertia + sc.plant.motor_inertia, b = sc.plant.link_damping + sc.plant.motor_damping;
    auto f = [&](double t, const Eigen::Vector4d& x, Eigen::Vector4d& xd) {
        flexarm::ControlOutput o;
        const flexarm::Measurement m{x[0], x[1], x[0], x[1]};  // no deflection: u = u_s
        flexarm::composite_control(c, flexarm::reference(sc.reference, t), m, x.tail<2>(), o);
        xd << x[1], (o.motor_torque - b * x[1]) / J, o.rate[0], o.rate[1];
    };
    Eigen::Vector4d x(sc.initial.state[0], sc.initial.state[1], sc.initial.J_hat, sc.initial.b_hat), k1, k2, k3, k4;
    const double h = sc.sim.dt;
    std::vector<double> q{x[0]};
    for (long long k = 0; k < sc.steps(); ++k) {
        const double t = static_cast<double>(k) * h;
        f(t, x, k1);
        f(t + h / 2, x + h / 2 * k1, k2);
        f(t + h / 2, x + h / 2 * k2, k3);
        f(t + h, x + h * k3, k4);
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        q.push_back(x[0]);
    }
    return q;
}

TEST(Composite, OnAStiffJointItTracksAsTheRigidAdaptiveLaw) {
    // Singular perturbation: q(t) = q_rigid(t) + O(1/K) with the fast mode damped (the box is never reached here).
    double last = 0.0;
    for (double K : {4e3, 4e4}) {
        Scenario sc = composite(K);
        sc.sim.dt = 2.5e-4;
        sc.sim.t_final = 6.0;
        sc.validate();
        const auto r = flexarm::simulate(sc);
        ASSERT_EQ(r.summary.status, "ok");
        const double d = max_diff(col(r, "q"), rigid_run(sc));
        if (last > 0.0) EXPECT_LT(d, 0.2 * last) << "K = " << K;
        last = d;
        EXPECT_LT(d, 0.05 * r.summary.max_abs_error) << "K = " << K;
    }
}

TEST(Composite, TheTraceIsItsLawContinuousAndSampled) {
    for (double T : {0.0, 2e-3}) {
        Scenario sc = composite();
        sc.controller.sample_period = T;
        sc.validate();
        const auto r = flexarm::simulate(sc);
        ASSERT_EQ(r.summary.status, "ok");
        const auto &t = col(r, "t"), &q = col(r, "q"), &qd = col(r, "q_dot"), &thd = col(r, "theta_dot"), &J = col(r, "J_hat"),
                   &b = col(r, "b_hat"), &s = col(r, "filtered_error"), &us = col(r, "desired_torque"), &u = col(r, "motor_torque");
        const long long m = sc.steps_per_sample() > 0 ? sc.steps_per_sample() : 1;
        const double lam = sc.controller.lambda;
        double worst = 0.0;
        for (std::size_t k = 0; k < t.size(); k += static_cast<std::size_t>(m)) {  // the controller's samples
            const auto ref = flexarm::reference(sc.reference, t[k]);
            const double e = q[k] - ref.q, qr = ref.q_dot - lam * e, qrr = ref.q_ddot - lam * (qd[k] - ref.q_dot);
            worst = std::max({worst, std::fabs(s[k] - (qd[k] - qr)), std::fabs(us[k] - (J[k] * qrr + b[k] * qr - sc.controller.k_s * s[k])),
                              std::fabs(u[k] - (us[k] - sc.controller.k_v * (thd[k] - qd[k])))});
        }
        EXPECT_LT(worst, 1e-9) << "T = " << T;
        EXPECT_LT(r.summary.rms_error, 0.02) << "T = " << T;
    }
}

TEST(Composite, RulesNameTheirKey) {
    auto expect_key = [](Scenario sc, const char* key) {
        try {
            sc.validate();
            ADD_FAILURE() << key << " accepted";
        } catch (const flexarm::ValidationError& e) {
            EXPECT_EQ(e.key(), key) << e.what();
        }
    };
    Scenario sc = composite(40.0, -1.0);
    expect_key(sc, "controller.k_v");
    sc = composite();
    sc.controller.k_v = std::nan("");
    expect_key(sc, "controller.k_v");
    sc = composite();
    sc.plant.kind = "flexible_link";
    expect_key(sc, "controller.kind");
    sc = composite();
    sc.controller.inner_loop = "backstepping";
    expect_key(sc, "controller.inner_loop");
    sc = composite();
    sc.controller.inner_loop = "servo_feedforward";
    expect_key(sc, "controller.inner_loop");
    sc = composite();
    sc.adaptation.stiffness = "estimate";
    expect_key(sc, "adaptation.stiffness");
    sc = composite();
    sc.controller.kind = "Composite";
    expect_key(sc, "controller.kind");
    composite().validate();  // and the kind itself is valid, sampled too
    sc = composite();
    sc.controller.sample_period = 2e-3;
    sc.controller.delay_samples = 1;
    sc.validate();
}

TEST(Registry, TheTableTakesControllerKindFromTheRegistry) {
    std::string choices, rules;
    bool k_v = false;
    const Scenario defaults;
    flexarm::describe(defaults, [&](const flexarm::Field& f, const auto&) {
        const std::string key = std::string(f.section) + "." + f.key;
        if (key == "controller.kind") choices = f.choices;
        if (key == "controller.k_v") k_v = f.core && f.rule == flexarm::Rule::nonnegative;
    });
    EXPECT_EQ(choices, "two_loop_adaptive|composite");
    EXPECT_TRUE(k_v);
    for (const auto& r : flexarm::cross_field_rules()) rules += r;
    EXPECT_NE(rules.find("controller.kind = composite"), std::string::npos);
    EXPECT_EQ(Scenario{}.controller.kind, std::get<0>(flexarm::ControllerKinds{}).name);  // the default is the first kind
}

}  // namespace
