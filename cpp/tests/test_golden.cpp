// The core against spec/golden: summary, the first 200 steps and the spaced samples, for every
// golden file there is; and a host that owns the clock (an FMU: HostContinuous, HostSampled) stepping
// the runner's loops gives the runner's trace.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common.hpp"

namespace {

using flexarm::test::load_scenario;
using flexarm::test::read_json;

std::vector<std::string> golden_names() {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(flexarm::test::spec_path("golden")))
        if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
    std::sort(out.begin(), out.end());
    return out;
}

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, MatchesSpecVectors) {
    const auto golden = read_json("golden/" + GetParam() + ".json");
    const double tol_summary = golden["tolerance"]["summary_abs"].get<double>();
    const double tol_trace = golden["tolerance"]["trace_abs"].get<double>();
    const auto sc = load_scenario(GetParam());
    const auto res = flexarm::simulate(sc);
    const auto& s = res.summary;
    const auto& g = golden["summary"];

    EXPECT_EQ(s.status, g["status"].get<std::string>());
    EXPECT_EQ(s.steps, g["steps"].get<long long>());
    EXPECT_NEAR(s.stop_time, g["stop_time"].get<double>(), tol_summary);
    const std::pair<const char*, double> fields[] = {
        {"rms_error", s.rms_error},     {"max_abs_error", s.max_abs_error}, {"J_hat_final", s.J_hat_final},
        {"b_hat_final", s.b_hat_final}, {"q_final", s.q_final},             {"q_dot_final", s.q_dot_final},
        {"theta_final", s.theta_final}, {"theta_dot_final", s.theta_dot_final}};
    for (const auto& [key, value] : fields) EXPECT_NEAR(value, g[key].get<double>(), tol_summary) << key;

    const auto& tr = res.trace;
    EXPECT_EQ(tr.names, flexarm::profile_columns());  // a profile run records exactly the profile's columns
    std::vector<const flexarm::Column*> cols;
    for (std::size_t j = 1; j < golden["columns"].size(); ++j) cols.push_back(tr.column(golden["columns"][j].get<std::string>()));
    double worst = 0.0;
    for (const char* block : {"head", "samples"}) {
        for (const auto& row : golden[block]) {
            const auto k = row[0].get<std::size_t>();
            ASSERT_LT(k, tr.size());
            for (std::size_t j = 0; j < cols.size(); ++j) {
                const double d = std::fabs((*cols[j])[k] - row[j + 1].get<double>());
                worst = std::max(worst, d);
                ASSERT_LE(d, tol_trace) << block << " k=" << k << " column " << golden["columns"][j + 1];
            }
        }
    }
    RecordProperty("worst_trace_deviation", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(Spec, Golden, ::testing::ValuesIn(golden_names()));

TEST(Golden, EveryLessonScenarioAndTheProjectionCaseHaveGoldens) {
    const auto names = golden_names();
    for (const char* n : {"benchmark", "soft_joint", "heavy_motor", "fast_adaptation", "rich_excitation", "setpoint", "projection_active"})
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(Golden, ProjectionGoldenReallyProjects) {
    // The bounds bind: J_hat sits on its upper bound and b_hat reaches its own, then leaves it.
    const auto sc = load_scenario("projection_active");
    const auto res = flexarm::simulate(sc);
    const auto& J = *res.trace.column("J_hat");
    const auto& b = *res.trace.column("b_hat");
    const auto on_J = std::count(J.begin(), J.end(), sc.adaptation.J_max);
    const auto on_b = std::count(b.begin(), b.end(), sc.adaptation.b_max);
    EXPECT_GT(on_J, 1000);
    EXPECT_GT(on_b, 1000);
    EXPECT_LT(b.back(), sc.adaptation.b_max);
}

TEST(Golden, LessonFigures) {
    const auto res = flexarm::simulate(load_scenario("benchmark"));
    EXPECT_EQ(res.summary.steps, 24000);
    EXPECT_EQ(res.trace.size(), 24001u);
    EXPECT_DOUBLE_EQ(res.trace.column("t")->back(), 12.0);
    EXPECT_NEAR(res.summary.rms_error, 0.005961, 5e-7);
    EXPECT_NEAR(res.summary.J_hat_final, 0.237432, 5e-7);
    EXPECT_NEAR(res.summary.b_hat_final, 0.026717, 5e-7);
}

TEST(Golden, DefaultScenarioIsTheBenchmarkFile) {
    auto expected = read_json("scenarios/json/benchmark.json");
    flexarm::Scenario defaults;
    defaults.description = expected["description"].get<std::string>();
    auto actual = flexarm::cli::to_json(defaults, true);
    // phases [] and [0, 0] mean the same reference.
    actual["reference"]["phases"] = expected["reference"]["phases"];
    EXPECT_EQ(actual, expected);
}

// A host that owns the clock (the FMUs of fmu/) steps the runner's loops with HostContinuous and
// HostSampled (sim/runner.hpp): communication steps of dt give the runner's trace row for row, bit
// for bit; a step split at 0.3 dt + 0.7 dt lands on the same grid point; a stop rule ends the host at
// the runner's step, its state the trace's last row.

/// (host, layout, trace, row k) => "" when every column of trace row k equals the host's signal of
/// that name (bit for bit), else the first that differs; the largest |difference| goes to *worst.
template <typename Host>
std::string row_mismatch(const Host& host, const flexarm::SignalLayout& layout, const flexarm::Trace& tr, std::size_t k,
                         double* worst = nullptr) {
    std::string first;
    for (std::size_t j = 0; j < tr.names.size(); ++j) {
        const std::size_t slot = layout.find(tr.names[j]);
        if (slot == layout.size()) return "no signal " + tr.names[j];
        const double a = host.signals()[slot], b = tr.data[j][k];
        if (a == b || (std::isnan(a) && std::isnan(b))) continue;
        if (worst) *worst = std::max(*worst, std::fabs(a - b));
        if (first.empty()) first = tr.names[j] + ": " + std::to_string(a) + " vs " + std::to_string(b);
    }
    return first;
}

/// The benchmark, sampled every 4th step with a delay, saturation and a noisy encoder.
flexarm::Scenario sampled_benchmark() {
    flexarm::Scenario sc = load_scenario("benchmark");
    sc.controller.sample_period = 2e-3;
    sc.controller.delay_samples = 1;
    sc.actuator.max_torque = 1.5;
    sc.sensing.link_counts = 4096;
    sc.sensing.link_noise = 1e-4;
    sc.validate();
    return sc;
}

/// (scenario, split) => steps the scenario's loop with a host by dt (split = true: every 10th grid
/// step as 0.3 dt + 0.7 dt) and compares every grid point with simulate()'s trace; returns the
/// largest |difference| (0 when bit for bit). A stop rule must stop the host where it stopped the run.
template <typename Host, typename Loop>
double host_against_runner(const flexarm::Scenario& sc, bool split) {
    const flexarm::Result res = flexarm::simulate(sc);
    const flexarm::Trace& tr = res.trace;
    const flexarm::LoopModel L(sc);
    const flexarm::LoopSignals S(L);
    Loop loop(L, S);
    Host host(loop, 0.0);
    const double dt = sc.sim.dt;
    double worst = 0.0;
    const char* status = nullptr;
    const char* reason = nullptr;
    for (std::size_t k = 0;; ++k) {
        EXPECT_EQ(host.grid_index(), static_cast<long long>(k));
        EXPECT_EQ(host.offset(), 0.0);
        EXPECT_EQ(host.time(), static_cast<double>(k) * dt);
        const std::string m = row_mismatch(host, S.layout, tr, k, &worst);
        if (!split) {
            EXPECT_EQ(m, "") << "row " << k;
        }
        if (k + 1 == tr.size()) {  // a stopped run: the step after its last row broke the rule
            if (!res.summary.ok()) status = host.advance(dt, &reason);
            break;
        }
        if (split && k % 10 == 3) {
            status = host.advance(0.3 * dt, &reason);
            if (status) break;
            EXPECT_EQ(host.grid_index(), static_cast<long long>(k));
            EXPECT_NEAR(host.offset(), 0.3 * dt, 1e-15);
            status = host.advance(0.7 * dt, &reason);
        } else {
            status = host.advance(dt, &reason);
        }
        if (status) break;
    }
    if (res.summary.ok()) {
        EXPECT_EQ(status, nullptr) << reason;
        EXPECT_EQ(host.grid_index(), res.summary.steps);
    } else {  // the step from the trace's last row broke the rule: the host stays on that row
        EXPECT_NE(status, nullptr);
        if (!status) return worst;
        EXPECT_EQ(std::string(status), res.summary.status);
        EXPECT_EQ(std::string(reason), res.summary.reason);
        EXPECT_EQ(host.grid_index(), res.summary.steps);
        EXPECT_EQ(host.stop_time(), res.summary.stop_time);
        EXPECT_EQ(row_mismatch(host, S.layout, tr, tr.size() - 1), "");
    }
    return worst;
}

using ContinuousLoop = flexarm::JointContinuousLoop<flexarm::TwoLoopLaw>;
using ContinuousHost = flexarm::HostContinuous<ContinuousLoop>;
using SampledHost = flexarm::HostSampled<flexarm::JointSampledLoop>;

TEST(HostSteps, ContinuousStepsOfDtAreTheRunnersTraceBitForBit) {
    EXPECT_EQ((host_against_runner<ContinuousHost, ContinuousLoop>(load_scenario("benchmark"), false)), 0.0);
}

TEST(HostSteps, SampledStepsOfDtAreTheRunnersTraceBitForBit) {
    EXPECT_EQ((host_against_runner<SampledHost, flexarm::JointSampledLoop>(sampled_benchmark(), false)), 0.0);
}

/// The largest |difference| between the rows of `coarse` (steps of dt) and the rows at the same
/// instants of `fine` (steps of dt/2: row 2k), over every column.
double halving_difference(const flexarm::Trace& coarse, const flexarm::Trace& fine) {
    EXPECT_EQ(fine.size(), 2 * coarse.size() - 1);
    double worst = 0.0;
    for (std::size_t j = 0; j < coarse.names.size(); ++j) {
        const flexarm::Column& b = flexarm::test::col(fine, coarse.names[j]);
        for (std::size_t k = 0; k < coarse.size() && 2 * k < b.size(); ++k) {
            const double a = coarse.data[j][k];
            if (!(std::isnan(a) && std::isnan(b[2 * k]))) worst = std::max(worst, std::fabs(a - b[2 * k]));
        }
    }
    return worst;
}

/// (scenario) => the deviation of its run at dt / 2 from its run at dt, on the grid of dt.
double halving_deviation(flexarm::Scenario sc) {
    const flexarm::Result coarse = flexarm::simulate(sc);
    sc.sim.dt /= 2;
    sc.validate();
    return halving_difference(coarse.trace, flexarm::simulate(sc).trace);
}

TEST(HostSteps, AStepSplitAt3To7LandsOnTheGrid) {
    // Every 10th grid step as two RK4 steps (0.3 dt, 0.7 dt): the grid and the controller's samples
    // stay where they were, and the states move by what RK4's local error C h^5 makes of it:
    // (1 - 0.3^5 - 0.7^5) C dt^5 on one step in ten, against (1 - 2 / 2^5) C dt^5 on every step when
    // all steps are halved, a ratio of about 0.09. The bound asserted: a quarter of the halving's.
    // sampled without quantisation or saturation, whose counts and flags a tiny change can flip
    flexarm::Scenario clean = load_scenario("benchmark");
    clean.controller.sample_period = 2e-3;
    clean.controller.delay_samples = 1;
    clean.validate();
    const double c = host_against_runner<ContinuousHost, ContinuousLoop>(load_scenario("benchmark"), true);
    const double s = host_against_runner<SampledHost, flexarm::JointSampledLoop>(clean, true);
    const double hc = halving_deviation(load_scenario("benchmark")), hs = halving_deviation(clean);
    RecordProperty("split_continuous", std::to_string(c) + " (halving " + std::to_string(hc) + ")");
    RecordProperty("split_sampled", std::to_string(s) + " (halving " + std::to_string(hs) + ")");
    std::printf("split 0.3/0.7 every 10th step: continuous %.3e (halving dt %.3e), sampled %.3e (halving dt %.3e)\n", c, hc, s, hs);
    EXPECT_GT(c, 0.0);  // the split steps are other RK4 steps, not the same numbers
    EXPECT_GT(s, 0.0);
    EXPECT_LE(c, 0.25 * hc);
    EXPECT_LE(s, 0.25 * hs);
}

TEST(HostSteps, AStopRuleStopsTheHostAtTheRunnersStep) {
    flexarm::Scenario sc = load_scenario("benchmark");
    sc.limits.max_velocity = 0.5;
    sc.validate();
    ASSERT_EQ(flexarm::simulate(sc).summary.status, "velocity_limit");
    host_against_runner<ContinuousHost, ContinuousLoop>(sc, false);
    flexarm::Scenario ss = sampled_benchmark();
    ss.limits.max_velocity = 0.5;
    ss.validate();
    ASSERT_EQ(flexarm::simulate(ss).summary.status, "velocity_limit");
    host_against_runner<SampledHost, flexarm::JointSampledLoop>(ss, false);
}

}  // namespace
