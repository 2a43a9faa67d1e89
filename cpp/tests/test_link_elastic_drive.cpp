// The flexible link behind an elastic joint (plant.drive = elastic): the one-joint benchmark as its
// rigid-link limit, the energy balance of motor, joint and link, the stiff-joint limit of the
// frequencies, and the closed loop with the two-loop law's motor servo.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common.hpp"
#include "flexarm/flexarm.hpp"

using namespace flexarm;

namespace {

/// The lesson's benchmark as a flexible-link scenario: no mode, the hub and the (light) beam making up
/// J_l, the hub's damping b_l, the benchmark's motor and joint behind it.
Scenario benchmark_as_link(const Scenario& bench) {
    Scenario sc = bench;
    sc.plant.kind = "flexible_link";
    sc.plant.drive = "elastic";
    sc.plant.modes = 0;
    sc.plant.beam_mass = 1e-3;
    sc.plant.hub_inertia = bench.plant.link_inertia - sc.plant.beam_mass * sc.plant.beam_length * sc.plant.beam_length / 3.0;
    sc.plant.hub_damping = bench.plant.link_damping;
    sc.validate();
    return sc;
}

double scale_of(const flexarm::Column& v) {
    double s = 0.0;
    for (double x : v) s = std::max(s, std::fabs(x));
    return std::max(s, 1.0);
}

/// Every profile column of `a` equals `b`'s within tol of its scale.
void expect_same_profile(const Trace& a, const Trace& b, double tol) {
    ASSERT_EQ(a.size(), b.size());
    for (const char* c : {"q", "q_dot", "theta", "theta_dot", "elastic_torque", "J_hat", "b_hat", "q_ref", "error", "filtered_error",
                          "desired_torque", "motor_torque"}) {
        const flexarm::Column* x = a.column(c);
        const flexarm::Column* y = b.column(c);
        ASSERT_NE(x, nullptr) << c;
        ASSERT_NE(y, nullptr) << c;
        const double s = scale_of(*y);
        double worst = 0.0;
        for (std::size_t k = 0; k < x->size(); ++k) worst = std::max(worst, std::fabs((*x)[k] - (*y)[k]));
        EXPECT_LE(worst, tol * s) << c;
    }
}

/// spec/scenarios/core/link_on_elastic_joint.toml: the Quanser link behind the Quanser joint's springs and servo.
Scenario link_on_joint() { return flexarm::test::load_core_scenario("link_on_elastic_joint"); }

}  // namespace

TEST(LinkElasticDrive, ARigidLinkBehindTheJointIsTheOneJointBenchmark) {
    const Scenario bench;  // the lesson's benchmark
    const Result want = simulate(bench);
    const Result got = simulate(benchmark_as_link(bench));
    ASSERT_TRUE(got.summary.ok()) << got.summary.reason;
    expect_same_profile(got.trace, want.trace, 1e-9);
    EXPECT_NEAR(got.summary.rms_error, want.summary.rms_error, 1e-9 * want.summary.rms_error);
}

TEST(LinkElasticDrive, ARigidLinkBehindTheJointIsTheOneJointBenchmarkUnderSampledControl) {
    Scenario bench;
    bench.controller.sample_period = 2e-3;
    bench.controller.delay_samples = 1;
    bench.actuator.max_torque = 8.0;
    bench.sensing.link_counts = 4096;
    bench.sensing.motor_counts = 4096;
    bench.disturbance.link.step = 0.5;
    bench.disturbance.link.step_time = 3.0;
    bench.disturbance.motor.sine_amplitude = 0.2;
    bench.disturbance.motor.sine_frequency = 9.0;
    bench.validate();
    const Result want = simulate(bench);
    const Result got = simulate(benchmark_as_link(bench));
    ASSERT_TRUE(got.summary.ok()) << got.summary.reason;
    expect_same_profile(got.trace, want.trace, 1e-9);
    for (const char* c : {"applied_torque", "saturated", "q_measured", "q_dot_measured", "theta_measured", "theta_dot_measured"}) {
        ASSERT_NE(want.trace.column(c), nullptr) << c;
        ASSERT_NE(got.trace.column(c), nullptr) << c;
        const auto &x = *got.trace.column(c), &y = *want.trace.column(c);
        for (std::size_t k = 0; k < x.size(); ++k) ASSERT_NEAR(x[k], y[k], 1e-9 * scale_of(y)) << c << " " << k;
    }
}

TEST(LinkElasticDrive, TheFirstFrequencyOfARigidLinkIsTheJointsOwn) {
    const Scenario sc = benchmark_as_link(Scenario{});
    const FlexibleLink m(sc.plant);
    const double J_l = m.modal.M_qq, want = std::sqrt(sc.plant.stiffness * (1.0 / J_l + 1.0 / sc.plant.motor_inertia));
    EXPECT_NEAR(first_link_frequency(m), want, 1e-12 * want);
    EXPECT_NEAR(want, elastic_frequency(Scenario{}.plant), 1e-9 * want);
}

TEST(LinkElasticDrive, AStiffJointTurnsTheMotorIntoHubInertia) {
    // K -> infinity: motor and hub move as one, so the modes are those of the rigid drive whose hub
    // carries J_h + J_m; the gap falls like 1/K.
    PlantParameters rigid;
    rigid.kind = "flexible_link";
    rigid.modes = 3;
    rigid.motor_inertia = 1.5e-3;
    rigid.hub_inertia = 2.08e-3 + rigid.motor_inertia;
    const FlexibleLink r(rigid);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es_r(r.stiffness_matrix(), r.mass_matrix(), Eigen::EigenvaluesOnly);
    double last_gap = 1.0;
    for (double K : {1e2, 1e3, 1e4, 1e5}) {
        PlantParameters p = rigid;
        p.hub_inertia = 2.08e-3;
        p.drive = "elastic";
        p.stiffness = K;
        const FlexibleLink m(p);
        const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.stiffness_matrix(), m.mass_matrix(), Eigen::EigenvaluesOnly);
        double gap = 0.0;
        for (int i = 1; i <= 3; ++i) gap = std::max(gap, std::fabs(std::sqrt(es.eigenvalues()[i] / es_r.eigenvalues()[i]) - 1.0));
        EXPECT_LT(gap, 0.2 * last_gap) << K;  // ten times stiffer: at least five times closer
        last_gap = gap;
    }
    EXPECT_LT(last_gap, 1e-4);
}

TEST(LinkElasticDrive, StoredEnergyChangesByThePowerThatFlowsIn) {
    PlantParameters p;
    p.kind = "flexible_link";
    p.drive = "elastic";
    p.modes = 4;
    p.modal_damping = 0.02;
    p.tip_mass = 0.01;
    p.stiffness = 3.0;
    p.joint_damping = 0.01;
    p.motor_inertia = 2e-3;
    p.motor_damping = 5e-3;
    const FlexibleLink m(p);
    ASSERT_EQ(m.nx(), 2 * (4 + 2));
    using X = Eigen::VectorXd;
    const int nx = m.nx();
    X x = X::Zero(nx + 1), next(nx + 1);
    x[m.theta_index()] = 0.05;  // a wound spring
    Rk4Data<X> w;
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(nx + 1);
    auto in = [](double t) { return PlantInput{0.02 * std::sin(7.0 * t), 0.004 * std::cos(3.0 * t), 0.01 * std::sin(40.0 * t)}; };
    auto f = [&](int, double t, const X& xs, X& xd) {
        const X xp = xs.head(nx);
        X xdp(nx);
        link_derivative(m, xp, in(t), xdp);
        xd.head(nx) = xdp;
        xd[nx] = link_power(m, xp, in(t));
    };
    const double E0 = link_energy(m, X(x.head(nx)));
    const double dt = 2e-4;
    for (int k = 0; k < 20000; ++k) {
        rk4_step(f, k * dt, x, dt, w, next);
        x = next;
    }
    const double E = link_energy(m, X(x.head(nx)));
    EXPECT_GT(E0, 1e-4);
    EXPECT_NEAR(E - E0, x[nx], 1e-8 * E0);
}

TEST(LinkElasticDrive, TheClosedLoopTracksThroughTheJointAndTheLink) {
    const Scenario sc = link_on_joint();
    const Result res = simulate(sc);
    ASSERT_TRUE(res.summary.ok()) << res.summary.reason;
    const Trace& tr = res.trace;
    const FlexibleLink m(sc.plant);
    const auto &q = *tr.column("q"), &th = *tr.column("theta"), &tau = *tr.column("elastic_torque"), &e = *tr.column("error");
    const auto &qd = *tr.column("q_dot"), &thd = *tr.column("theta_dot");
    ASSERT_NE(tr.column("root_moment"), nullptr);
    ASSERT_NE(tr.column("eta_3"), nullptr);
    double late = 0.0, early = 0.0, deflection = 0.0;
    std::size_t n_late = 0, n_early = 0;
    for (std::size_t k = 0; k < tr.size(); ++k) {
        EXPECT_NEAR(tau[k], sc.plant.stiffness * (th[k] - q[k]) + sc.plant.joint_damping * (thd[k] - qd[k]), 1e-14);
        deflection = std::max(deflection, std::fabs(th[k] - q[k]));
        const double t = static_cast<double>(k) * sc.sim.dt;
        if (t < 3.0) early += e[k] * e[k], ++n_early;
        if (t > 9.0) late += e[k] * e[k], ++n_late;
    }
    EXPECT_GT(deflection, 1e-3);  // the joint does deflect
    EXPECT_LT(std::sqrt(late / n_late), 0.05 * 0.3);  // tracks to 5% of the reference's amplitude
    EXPECT_LT(std::sqrt(late / n_late), std::sqrt(early / n_early));
    // The summary's first frequency is that of motor, joint and link together, below the link's on a fixed hub.
    Scenario rigid = sc;
    rigid.plant.drive = "rigid";
    const double w_rigid = first_link_frequency(FlexibleLink(rigid.plant));
    ASSERT_TRUE(res.summary.link.has_value());
    EXPECT_NEAR(res.summary.link->first_frequency, first_link_frequency(m), 1e-12);
    EXPECT_LT(res.summary.link->first_frequency, w_rigid);
}

TEST(LinkElasticDrive, TheRulesNameTheirKeys) {
    Scenario sc = link_on_joint();
    sc.plant.drive = "rigid";
    sc.plant.modes = 0;
    flexarm::test::expect_rule(sc, "plant.modes");
    sc = link_on_joint();
    sc.plant.modes = 0;
    sc.link.notch = "command";
    flexarm::test::expect_rule(sc, "link.notch_frequency");
    sc = link_on_joint();
    sc.initial.state = {0.0, 0.0, 0.1, 0.0};  // a wound joint is a valid start behind an elastic joint
    EXPECT_TRUE(simulate(sc).summary.ok());
    sc.plant.drive = "rigid";
    flexarm::test::expect_rule(sc, "initial.state");
}
