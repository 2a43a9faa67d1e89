// sim.record_every: the trace keeps samples 0, e, 2e, ... and the last one, each row equal to the
// full trace's row; the summary is taken over every sample, so it is the full run's, bit for bit.
#include <gtest/gtest.h>

#include <string>

#include "common.hpp"

namespace {

using flexarm::Result;
using flexarm::Scenario;
using flexarm::test::load_scenario;

void expect_same_summary(const flexarm::Summary& a, const flexarm::Summary& b) {
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.stop_time, b.stop_time);
    EXPECT_EQ(a.rms_error, b.rms_error);
    EXPECT_EQ(a.max_abs_error, b.max_abs_error);
    EXPECT_EQ(a.peak_deflection, b.peak_deflection);
    EXPECT_EQ(a.peak_elastic_torque, b.peak_elastic_torque);
    EXPECT_EQ(a.saturation_fraction, b.saturation_fraction);
    EXPECT_EQ(a.J_hat_final, b.J_hat_final);
    EXPECT_EQ(a.b_hat_final, b.b_hat_final);
    EXPECT_EQ(a.q_final, b.q_final);
    EXPECT_EQ(a.q_dot_final, b.q_dot_final);
    EXPECT_EQ(a.theta_final, b.theta_final);
    EXPECT_EQ(a.theta_dot_final, b.theta_dot_final);
}

/// (scenario, stride) => runs it at stride 1 and at `every`; checks rows and summary.
void check_stride(Scenario sc, long long every) {
    sc.sim.record_every = 1;
    const Result full = flexarm::simulate(sc);
    sc.sim.record_every = every;
    sc.validate();
    const Result thin = flexarm::simulate(sc);
    expect_same_summary(thin.summary, full.summary);
    ASSERT_EQ(thin.trace.names, full.trace.names);
    const std::size_t samples = full.trace.size();
    const std::size_t e = static_cast<std::size_t>(every);
    const std::size_t expect_rows = (samples - 1) / e + 1 + ((samples - 1) % e ? 1 : 0);
    ASSERT_EQ(thin.trace.size(), expect_rows) << "stride " << every;
    for (std::size_t j = 0; j < full.trace.names.size(); ++j) {
        const auto& a = thin.trace.data[j];
        const auto& b = full.trace.data[j];
        for (std::size_t i = 0; i + 1 < a.size(); ++i) ASSERT_EQ(a[i], b[i * e]) << full.trace.names[j] << " row " << i;
        ASSERT_EQ(a.back(), b.back()) << full.trace.names[j] << " last row";
    }
}

TEST(RecordEvery, ContinuousRunKeepsEveryKthRowAndTheFullSummary) {
    const Scenario sc = load_scenario("benchmark");
    check_stride(sc, 7);     // 24,000 is not a multiple of 7: the last sample is an extra row
    check_stride(sc, 10);    // t_N on the stride
    check_stride(sc, 24000); // two rows: t_0 and t_N
    check_stride(sc, 50000); // more than N: t_0 and t_N
}

TEST(RecordEvery, SampledRunWithOptionsKeepsTheFullSummary) {
    Scenario sc = load_scenario("benchmark");
    sc.controller.sample_period = 2e-3;
    sc.controller.delay_samples = 1;
    sc.actuator.max_torque = 1.5;   // saturates: the saturation share comes from every sample
    sc.sensing.link_counts = 4096;
    sc.sensing.link_noise = 1e-4;
    check_stride(sc, 9);
}

TEST(RecordEvery, AStoppedRunKeepsItsLastSample) {
    Scenario sc = load_scenario("benchmark");
    sc.limits.max_velocity = 0.5;
    check_stride(sc, 13);
    sc.sim.record_every = 13;
    const Result r = flexarm::simulate(sc);
    EXPECT_EQ(r.summary.status, "velocity_limit");
    EXPECT_NEAR(r.summary.stop_time, r.trace.column("t")->back() + sc.sim.dt, 1e-12);
}

TEST(RecordEvery, FlexibleLinkRunKeepsTheFullSummary) {
    Scenario sc;
    sc.plant.kind = "flexible_link";
    sc.controller.lambda = 6.0;
    sc.controller.k_s = 0.05;
    sc.adaptation.gamma_J = 0.05;
    sc.adaptation.gamma_b = 0.05;
    sc.adaptation.J_min = 1e-3;
    sc.adaptation.J_max = 2e-2;
    sc.adaptation.b_min = 0.0;
    sc.adaptation.b_max = 0.1;
    sc.initial.J_hat = 4e-3;
    sc.initial.b_hat = 0.0;
    sc.sim.dt = 1e-4;
    sc.sim.t_final = 0.5;
    sc.validate();
    check_stride(sc, 6);
}

TEST(RecordEvery, TheTraceSizeRuleCountsKeptRowsAndSuggestsAStride) {
    Scenario sc = load_scenario("benchmark");
    sc.sim.t_final = 25000.0;  // N = 5e7: 5e7 + 1 samples, over the cap
    try {
        sc.validate();
        FAIL() << "accepted a 5e7-sample trace";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "sim.t_final");
        EXPECT_NE(std::string(e.what()).find("sim.record_every = 6"), std::string::npos) << e.what();
    }
    sc.sim.record_every = 6;  // 8,333,335 rows
    EXPECT_NO_THROW(sc.validate());
    sc.sim.record_every = 0;
    try {
        sc.validate();
        FAIL() << "accepted record_every = 0";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "sim.record_every");
    }
}

}  // namespace
