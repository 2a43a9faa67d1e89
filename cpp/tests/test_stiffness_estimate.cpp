// adaptation.stiffness = "estimate": K_hat from the motor side (control/stiffness_estimator.hpp,
// docs/analysis.md "Unknown stiffness"). Checked against what the derivation says: with the true K
// as the nominal the filtered identity y_f = K phi holds, so K_hat stays at K (also from a moving
// start, which tests the theta'(0) term); from a wrong nominal |K_hat - K| never grows and reaches
// K; and once it has, the run tracks as the known-K design does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace {

using flexarm::Result;
using flexarm::Scenario;
using flexarm::test::load_scenario;

using flexarm::test::col;

/// RMS of the tracking error over t >= t0.
double late_rms(const Result& r, double t0) {
    const auto& t = col(r, "t");
    const auto& e = col(r, "error");
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= t0) {
            sum += e[k] * e[k];
            ++n;
        }
    return std::sqrt(sum / static_cast<double>(n));
}

Scenario estimating(double K_nominal) {
    Scenario sc = load_scenario("benchmark");
    sc.adaptation.stiffness = "estimate";
    sc.controller.stiffness = K_nominal;
    sc.validate();
    return sc;
}

TEST(StiffnessEstimate, WithTheTrueKAsNominalTheEstimateStaysAtK) {
    const Result known = flexarm::simulate(load_scenario("benchmark"));
    Scenario sc = estimating(40.0);
    const Result est = flexarm::simulate(sc);
    ASSERT_TRUE(est.summary.ok());
    double dk = 0.0;
    for (double k : col(est, "K_hat")) dk = std::max(dk, std::fabs(k - 40.0));
    EXPECT_LT(dk, 1e-6);
    double dq = 0.0;
    for (std::size_t k = 0; k < col(known, "q").size(); ++k) dq = std::max(dq, std::fabs(col(known, "q")[k] - col(est, "q")[k]));
    EXPECT_LT(dq, 1e-8);
    // A moving start: the filtered acceleration's theta'(0) e^(-a t) term keeps the identity exact.
    sc.initial.state = {0.0, 0.5, 0.0, 0.5};
    const Result moving = flexarm::simulate(sc);
    dk = 0.0;
    for (double k : col(moving, "K_hat")) dk = std::max(dk, std::fabs(k - 40.0));
    EXPECT_LT(dk, 1e-6);
}

TEST(StiffnessEstimate, AWrongNominalKIsCorrectedAndTrackingRecovers) {
    const Result known = flexarm::simulate(load_scenario("benchmark"));
    const double known_late = late_rms(known, 6.0);
    for (double K_nominal : {20.0, 80.0}) {
        const Result est = flexarm::simulate(estimating(K_nominal));
        ASSERT_TRUE(est.summary.ok()) << K_nominal;
        const auto& K_hat = col(est, "K_hat");
        // |K_hat - K| never grows (K_tilde' = -gamma phi^2 K_tilde / (1 + phi^2)), up to round-off.
        for (std::size_t k = 1; k < K_hat.size(); ++k)
            ASSERT_LE(std::fabs(K_hat[k] - 40.0), std::fabs(K_hat[k - 1] - 40.0) + 1e-9) << K_nominal << " at " << k;
        EXPECT_NEAR(K_hat.back(), 40.0, 1e-3 * 40.0) << K_nominal;
        EXPECT_NEAR(late_rms(est, 6.0), known_late, 0.05 * known_late) << K_nominal;
    }
    // Without the estimate, a nominal K twice too large costs late tracking (the same gains).
    Scenario wrong = load_scenario("benchmark");
    wrong.controller.stiffness = 80.0;
    EXPECT_GT(late_rms(flexarm::simulate(wrong), 6.0), 1.3 * known_late);
}

TEST(StiffnessEstimate, RulesNameTheKey) {
    Scenario sc = estimating(20.0);
    sc.controller.sample_period = 1e-3;
    try {
        sc.validate();
        FAIL() << "accepted the estimate under sampled control";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "adaptation.stiffness");
    }
    sc = estimating(20.0);
    sc.adaptation.stiffness_filter = 0.0;
    try {
        sc.validate();
        FAIL() << "accepted a zero filter corner";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "adaptation.stiffness_filter");
    }
}

}  // namespace
