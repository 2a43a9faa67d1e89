// The core against spec/golden: summary, the first 200 steps and the spaced samples, for every
// golden file there is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

}  // namespace
