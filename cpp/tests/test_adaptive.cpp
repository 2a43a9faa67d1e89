// sim.integrator = dopri5 (sim/adaptive.hpp through sim/runner.hpp): the pair against exact
// solutions, its error against the tolerance, the runs of the one joint (continuous and sampled) and
// of the flexible link against RK4 at a small step, the energy balance of the unforced plant, the
// step-size floor and the keys' rules.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common.hpp"

namespace {

using flexarm::Dopri5;
using flexarm::IntegratorSettings;
using flexarm::Result;
using flexarm::Scenario;
using V2 = Eigen::Matrix<double, 2, 1>;

/// x'' + 2 z w x' + w^2 x = 0 as x' = A x, and its exact solution exp(A t) x0.
constexpr double kW = 7.0, kZ = 0.05;
void oscillator(double, const V2& x, V2& xd) { xd << x[1], -kW * kW * x[0] - 2.0 * kZ * kW * x[1]; }
V2 exact(double t) {  // x0 = (1, 0)
    const double wd = kW * std::sqrt(1.0 - kZ * kZ), s = kZ * kW, e = std::exp(-s * t);
    V2 x;
    x << e * (std::cos(wd * t) + s / wd * std::sin(wd * t)), -e * (kW * kW / wd) * std::sin(wd * t);
    return x;
}

/// (rtol) => max over t = 0.05, 0.10, ..., 2 of |x(t) - exp(A t) x0| from the dense output, and the figures.
double oscillator_error(double rtol, flexarm::IntegrationFigures* fig = nullptr) {
    const V2 x0 = exact(0.0);
    Dopri5<V2> ig(IntegratorSettings{true, rtol, rtol * 1e-3}, 2.0, x0);
    ig.start(0.0, x0);
    double worst = 0.0;
    V2 x;
    for (int k = 1; k <= 40; ++k) {
        const double tk = 0.05 * k;
        while (ig.t() < tk) EXPECT_TRUE(ig.step(oscillator, 2.0));
        ig.interpolate(tk, x);
        worst = std::max(worst, (x - exact(tk)).cwiseAbs().maxCoeff());
    }
    EXPECT_EQ(ig.t(), 2.0);  // the last step ends on t_end exactly
    worst = std::max(worst, (ig.x() - exact(2.0)).cwiseAbs().maxCoeff());
    if (fig) *fig = ig.figures();
    return worst;
}

TEST(Dopri5, LinearProblemMatchesTheMatrixExponential) {
    flexarm::IntegrationFigures fig;
    const double err = oscillator_error(1e-10, &fig);
    EXPECT_LT(err, 2e-9);  // |x| <= 7: a few rtol over 14 periods
    EXPECT_GT(fig.accepted, 100);
    EXPECT_EQ(fig.evaluations, 2 + 6 * (fig.accepted + fig.rejected));  // FSAL: one start, one hinit, 6 per try
    EXPECT_LE(fig.min_step, fig.median_step);
    EXPECT_LE(fig.median_step, fig.max_step);
}

TEST(Dopri5, ErrorFollowsTheTolerance) {
    const double e5 = oscillator_error(1e-5), e7 = oscillator_error(1e-7), e9 = oscillator_error(1e-9);
    // roughly proportional: each 100x tighter tolerance gives 100x (within 10x either way) smaller error
    EXPECT_GT(e5 / e7, 10.0) << e5 << " " << e7;
    EXPECT_LT(e5 / e7, 1000.0) << e5 << " " << e7;
    EXPECT_GT(e7 / e9, 10.0) << e7 << " " << e9;
    EXPECT_LT(e7 / e9, 1000.0) << e7 << " " << e9;
}

TEST(Dopri5, FiniteTimeBlowUpStopsAtTheStepFloor) {
    Eigen::Matrix<double, 1, 1> x;
    x << 1.0;  // x' = x^2: x = 1/(1 - t), infinite at t = 1
    Dopri5<Eigen::Matrix<double, 1, 1>> ig(IntegratorSettings{true, 1e-6, 1e-9}, 2.0, x);
    ig.start(0.0, x);
    auto f = [](double, const Eigen::Matrix<double, 1, 1>& y, Eigen::Matrix<double, 1, 1>& yd) { yd = y.cwiseProduct(y); };
    bool ok = true;
    for (int i = 0; i < 100000 && ok && ig.t() < 2.0; ++i) ok = ig.step(f, 2.0);
    ASSERT_FALSE(ok);
    EXPECT_NEAR(ig.t(), 1.0, 1e-3);  // gives up at the pole
    EXPECT_NE(ig.failure().find("below 1e-12 t_final"), std::string::npos) << ig.failure();
}

/// The unforced, undamped plant keeps its energy to the tolerance.
TEST(Dopri5, UnforcedPlantKeepsItsEnergy) {
    flexarm::PlantParameters p{};
    p.link_damping = p.motor_damping = 0.0;
    const flexarm::FlexibleJoint1 m(p);
    flexarm::FlexibleJoint1::State x;
    x << 0.0, 0.3, 0.1, -0.5;
    const double e0 = flexarm::plant_energy(m, x);
    Dopri5<flexarm::FlexibleJoint1::State> ig(IntegratorSettings{true, 1e-10, 1e-13}, 2.0, x);
    ig.start(0.0, x);
    auto f = [&](double, const flexarm::FlexibleJoint1::State& y, flexarm::FlexibleJoint1::State& yd) {
        flexarm::plant_derivative(m, y, flexarm::PlantInput{}, yd);
    };
    while (ig.t() < 2.0) ASSERT_TRUE(ig.step(f, 2.0));
    EXPECT_LT(std::fabs(flexarm::plant_energy(m, ig.x()) - e0) / e0, 1e-8);
}

/// The smallest loop on the runner: x' = x^2 from x = 1, infinite at t = 1 (q = x in the trace).
struct BlowUpLoop {
    using State = Eigen::Matrix<double, 1, 1>;
    flexarm::SignalLayout lay;
    BlowUpLoop() {
        for (const char* c : {"t", "error", "elastic_torque", "q", "q_dot", "theta", "theta_dot", "J_hat", "b_hat"}) lay.add(c, "");
    }
    flexarm::Timing timing() const { return {0.01, 200, 1, 0, flexarm::Limits{}, IntegratorSettings{true, 1e-6, 1e-9}}; }
    const flexarm::SignalLayout& layout() const { return lay; }
    static flexarm::SummaryColumns summary_columns() { return flexarm::SummaryColumns::profile(); }
    static int joints() { return 1; }
    void stop_outputs(const State&, flexarm::PlantOutputs* y) const { y[0] = flexarm::PlantOutputs{}; }
    void track(flexarm::Recorder&) const {}
    void finish(flexarm::Summary&, const flexarm::Recorder&, const flexarm::Trace&, long long) const {}
    State initial() const { return State::Ones(); }
    void begin_sample(long long) const {}
    void derivative(int, double, const State& x, State& xd, double*) const { xd = x.cwiseProduct(x); }
    void post_step(State&) const {}
    void write_sample(double t, const State& x, double* sig) const {
        for (std::size_t i = 0; i < lay.size(); ++i) sig[i] = 0.0;
        sig[0] = t;
        sig[3] = x[0];
    }
};

TEST(AdaptiveRuns, StepFloorStopsTheRunAndKeepsTheTrace) {
    BlowUpLoop loop;
    const Result r = flexarm::run_continuous(loop);
    EXPECT_EQ(r.summary.status, "diverged");
    EXPECT_NE(r.summary.reason.find("below 1e-12 t_final"), std::string::npos) << r.summary.reason;
    EXPECT_NEAR(r.summary.stop_time, 1.0, 0.011);  // at the pole (an explicit step may just cross it)
    // the trace kept up to the sample before the failing one
    ASSERT_EQ(r.trace.size(), static_cast<std::size_t>(std::llround(r.summary.stop_time / 0.01)));
    const auto& q = *r.trace.column("q");
    EXPECT_NEAR(q[99], 100.0, 1e-2);  // 1/(1 - 0.99) from the dense output, 1e-4 relative so close to the pole
    ASSERT_TRUE(r.summary.integration.has_value());
}

Scenario with(Scenario sc, const std::string& integrator, double dt, double rtol = 1e-6) {
    sc.sim.integrator = integrator;
    sc.sim.dt = dt;
    sc.sim.rtol = rtol;
    sc.sim.atol = rtol * 1e-3;
    sc.validate();
    return sc;
}

/// The final state of the one-joint profile, scaled by 1 + |x|.
double final_difference(const flexarm::Summary& a, const flexarm::Summary& b) {
    const double xa[] = {a.q_final, a.q_dot_final, a.theta_final, a.theta_dot_final, a.J_hat_final, a.b_hat_final};
    const double xb[] = {b.q_final, b.q_dot_final, b.theta_final, b.theta_dot_final, b.J_hat_final, b.b_hat_final};
    double d = 0.0;
    for (int i = 0; i < 6; ++i) d = std::max(d, std::fabs(xa[i] - xb[i]) / (1.0 + std::fabs(xb[i])));
    return d;
}

TEST(AdaptiveRuns, BenchmarkAgreesWithRk4AtASmallStep) {
    Scenario sc = flexarm::test::load_scenario("benchmark");
    sc.sim.t_final = 0.3;
    const Result fine = flexarm::simulate(with(sc, "rk4", 2.5e-5));
    const Result dp = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-10));
    ASSERT_TRUE(dp.summary.ok()) << dp.summary.reason;
    EXPECT_LT(final_difference(dp.summary, fine.summary), 1e-8);
    ASSERT_TRUE(dp.summary.integration.has_value());
    EXPECT_FALSE(fine.summary.integration.has_value());
    // the trace keeps the output grid t_k = k dt
    const auto& t = *dp.trace.column("t");
    ASSERT_EQ(t.size(), 601u);
    for (std::size_t k = 0; k < t.size(); ++k) ASSERT_EQ(t[k], static_cast<double>(k) * 5e-4);
    const auto& q = *dp.trace.column("q");
    const auto& qf = *fine.trace.column("q");
    for (std::size_t k = 0; k < t.size(); k += 50) EXPECT_NEAR(q[k], qf[20 * k], 1e-8) << "sample " << k;
    EXPECT_EQ(dp.summary.integration->evaluations, 2 + 601 + 6 * (dp.summary.integration->accepted + dp.summary.integration->rejected));
}

TEST(AdaptiveRuns, StopRulesAreCheckedOnTheGrid) {
    Scenario sc = flexarm::test::load_scenario("benchmark");
    sc.sim.t_final = 0.3;
    const Result free = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-8));
    const auto& q = *free.trace.column("q");
    const auto& th = *free.trace.column("theta");
    std::vector<double> d(q.size());
    double peak = 0.0;
    for (std::size_t k = 0; k < q.size(); ++k) peak = std::max(peak, std::fabs(d[k] = th[k] - q[k]));
    sc.limits.max_deflection = 0.5 * peak;
    const Result stopped = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-8));
    EXPECT_EQ(stopped.summary.status, "deflection_limit");
    std::size_t first = 0;
    while (std::fabs(d[first]) <= 0.5 * peak) ++first;
    EXPECT_EQ(stopped.summary.stop_time, static_cast<double>(first) * 5e-4);
    EXPECT_EQ(stopped.trace.size(), first);  // up to the sample before the failing one, as with rk4
}

TEST(AdaptiveRuns, SampledControlEndsAStepAtEveryControllerSample) {
    Scenario sc = flexarm::test::load_scenario("benchmark");
    sc.sim.t_final = 0.3;
    sc.controller.sample_period = 2e-3;
    const Result fine = flexarm::simulate(with(sc, "rk4", 2.5e-5));
    const Result dp = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-10));
    ASSERT_TRUE(dp.summary.ok()) << dp.summary.reason;
    EXPECT_LT(final_difference(dp.summary, fine.summary), 1e-8);
    EXPECT_GE(dp.summary.integration->accepted, 150);  // at least one step per hold
    // a loose tolerance still steps to each sample: far better than the hold's jump in the command
    const Result loose = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-4));
    EXPECT_LT(final_difference(loose.summary, fine.summary), 1e-4);
}

TEST(AdaptiveRuns, FlexibleLinkAgreesWithRk4AtASmallStep) {
    Scenario sc = flexarm::test::load_core_scenario("quanser_flexible_link");
    sc.sim.t_final = 0.1;
    const Result fine = flexarm::simulate(with(sc, "rk4", 2.5e-5));
    const Result dp = flexarm::simulate(with(sc, "dopri5", 5e-4, 1e-10));
    ASSERT_TRUE(dp.summary.ok()) << dp.summary.reason;
    ASSERT_TRUE(dp.summary.link.has_value());
    EXPECT_LT(final_difference(dp.summary, fine.summary), 1e-8);
}

TEST(AdaptiveRuns, Rk4IsTheDefaultAndUnchanged) {
    Scenario sc = flexarm::test::load_scenario("benchmark");
    EXPECT_EQ(sc.sim.integrator, "rk4");
    sc.sim.t_final = 0.05;
    const Result a = flexarm::simulate(sc);
    sc.sim.rtol = 1e-3;  // ignored by rk4
    sc.sim.atol = 1e-2;
    const Result b = flexarm::simulate(sc);
    EXPECT_EQ(a.summary.q_final, b.summary.q_final);
    EXPECT_EQ(a.summary.rms_error, b.summary.rms_error);
    EXPECT_FALSE(b.summary.integration.has_value());
}

TEST(AdaptiveRuns, BadKeysAreRefusedNamingTheKey) {
    const Scenario base = flexarm::test::load_scenario("benchmark");
    auto refused = [&](auto edit, const std::string& key, const std::string& text) {
        Scenario sc = base;
        edit(sc);
        try {
            sc.validate();
            ADD_FAILURE() << "accepted, expected " << key;
        } catch (const flexarm::ValidationError& e) {
            EXPECT_EQ(e.key(), key);
            EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        }
    };
    refused([](Scenario& s) { s.sim.integrator = "euler"; }, "sim.integrator", "must be one of");
    refused([](Scenario& s) { s.sim.rtol = 0.0; }, "sim.rtol", "> 0");
    refused([](Scenario& s) { s.sim.rtol = 1.0; }, "sim.rtol", "< 1");
    refused([](Scenario& s) { s.sim.rtol = std::nan(""); }, "sim.rtol", "finite");
    refused([](Scenario& s) { s.sim.atol = 0.0; }, "sim.atol", "> 0");
    refused([](Scenario& s) { s.sim.atol = INFINITY; }, "sim.atol", "finite");
}

}  // namespace
