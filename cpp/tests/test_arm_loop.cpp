// The n-joint arm loop: with one joint and no gravity it is the one-joint benchmark (every golden of
// spec/golden within its tolerance, and the core's own one-joint runs with the core-v2 options);
// the energy rate of the open-loop elastic arm; the errors that name a key.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <nlohmann/json.hpp>

#include "flexarm/arm/arm_loop.hpp"
#include "flexarm/arm/transmissions.hpp"
#include "flexarm/flexarm.hpp"

namespace {

using Eigen::VectorXd;
using flexarm::Scenario;

std::string spec(const std::string& rel) { return std::string(FLEXARM_SPEC_DIR) + "/" + rel; }

nlohmann::json read_json(const std::string& rel) {
    std::ifstream in(spec(rel));
    return nlohmann::json::parse(in);
}

/// A spec/scenarios/json file into a Scenario, through the description table.
Scenario load(const std::string& name) {
    const auto doc = read_json("scenarios/json/" + name + ".json");
    Scenario sc;
    flexarm::describe(sc, [&](const flexarm::Field& f, auto&& field) {
        using T = std::decay_t<decltype(field)>;
        const nlohmann::json* v = nullptr;
        if (!*f.section) v = doc.contains(f.key) ? &doc[f.key] : nullptr;
        else if (doc.contains(f.section) && doc[f.section].contains(f.key)) v = &doc[f.section][f.key];
        if (!v) return;
        if constexpr (std::is_same_v<T, flexarm::Bounds<double>>) {
            field.min = (*v)[0].get<double>();
            field.max = (*v)[1].get<double>();
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
            if (v->is_number()) field = v->get<double>();
        } else {
            field = v->get<T>();
        }
    });
    sc.validate();
    return sc;
}

/// The one-joint scenario as an arm of one link turning about a vertical axis (gravity has no
/// moment about it), with the same inertia, damping, motor, estimates and bounds.
Scenario as_arm(Scenario sc) {
    const auto dir = std::filesystem::temp_directory_path() / "flexarm-arm-tests";
    std::filesystem::create_directories(dir);
    const auto path = dir / ("one_link_" + std::to_string(sc.plant.link_inertia) + ".urdf");
    std::ofstream(path) << "<robot name=\"one\"><link name=\"base\"/><link name=\"link\"><inertial><origin xyz=\"0 0 0\"/>"
                           "<mass value=\"1\"/><inertia ixx=\"0.2\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\""
                        << flexarm::detail::show(sc.plant.link_inertia)
                        << "\"/></inertial></link><joint name=\"joint\" type=\"revolute\"><parent link=\"base\"/>"
                           "<child link=\"link\"/><axis xyz=\"0 0 1\"/><limit lower=\"-100\" upper=\"100\" effort=\"1\" velocity=\"1\"/>"
                           "</joint></robot>";
    auto& a = sc.arm;
    sc.plant.kind = "flexible_joint";
    a.urdf = path.string();
    a.stiffness = {sc.plant.stiffness};
    a.motor_inertia = {sc.plant.motor_inertia};
    a.motor_damping = {sc.plant.motor_damping};
    a.link_damping = {sc.plant.link_damping};
    a.joint_damping = {sc.plant.joint_damping};
    a.initial_estimates = {1.0, 0, 0, 0, 0.2, 0, 0.2, 0, 0, sc.initial.J_hat, sc.initial.b_hat};
    const double big = 1e9;
    a.estimate_min = {0, -big, -big, -big, 0, -big, 0, -big, -big, sc.adaptation.J_min, sc.adaptation.b_min};
    a.estimate_max = {big, big, big, big, big, big, big, big, big, sc.adaptation.J_max, sc.adaptation.b_max};
    // a_0 of the leakage is a_hat(0): the one-joint runs below keep J_nominal, b_nominal at initial.
    return sc;
}

const std::pair<const char*, const char*> kColumns[] = {{"t", "t"},         {"q", "q_1"},         {"q_ref", "q_ref_1"},
                                                        {"theta", "theta_1"}, {"J_hat", "Izz_hat_1"}, {"b_hat", "b_hat_1"},
                                                        {"error", "error_1"}, {"q_dot", "q_dot_1"}, {"theta_dot", "theta_dot_1"},
                                                        {"filtered_error", "filtered_error_1"}, {"elastic_torque", "elastic_torque_1"},
                                                        {"desired_torque", "desired_torque_1"}, {"motor_torque", "motor_torque_1"}};

std::string arm_column(const std::string& one) {
    for (const auto& [a, b] : kColumns)
        if (one == a) return b;
    return one;
}

class ArmGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(ArmGolden, OneJointWithoutGravityReproducesTheGolden) {
    const auto golden = read_json("golden/" + GetParam() + ".json");
    const double tol_summary = golden["tolerance"]["summary_abs"].get<double>();
    const double tol_trace = golden["tolerance"]["trace_abs"].get<double>();
    const auto res = flexarm::simulate(as_arm(load(GetParam())));
    const auto& s = res.summary;
    // One joint: the arm's lowest elastic mode is the lesson's omega_e = sqrt(K (1/J_l + 1/J_m)).
    ASSERT_TRUE(s.arm_first_frequency.has_value());
    const double omega_e = flexarm::elastic_frequency(load(GetParam()).plant);
    EXPECT_NEAR(*s.arm_first_frequency, omega_e, 1e-12 * omega_e);
    const auto& g = golden["summary"];
    EXPECT_EQ(s.status, g["status"].get<std::string>());
    EXPECT_EQ(s.steps, g["steps"].get<long long>());
    const std::pair<const char*, double> fields[] = {
        {"rms_error", s.rms_error},     {"max_abs_error", s.max_abs_error}, {"J_hat_final", s.J_hat_final},
        {"b_hat_final", s.b_hat_final}, {"q_final", s.q_final},             {"q_dot_final", s.q_dot_final},
        {"theta_final", s.theta_final}, {"theta_dot_final", s.theta_dot_final}};
    for (const auto& [key, value] : fields) EXPECT_NEAR(value, g[key].get<double>(), tol_summary) << key;
    double worst = 0.0;
    for (const char* block : {"head", "samples"})
        for (const auto& row : golden[block]) {
            const auto k = row[0].get<std::size_t>();
            for (std::size_t j = 1; j < golden["columns"].size(); ++j) {
                const auto* col = res.trace.column(arm_column(golden["columns"][j].get<std::string>()));
                ASSERT_NE(col, nullptr);
                ASSERT_LT(k, col->size());
                worst = std::max(worst, std::fabs((*col)[k] - row[j].get<double>()));
            }
        }
    RecordProperty("worst_trace_deviation", flexarm::detail::show(worst));
    EXPECT_LE(worst, tol_trace);
}

INSTANTIATE_TEST_SUITE_P(Spec, ArmGolden,
                         ::testing::Values("benchmark", "fast_adaptation", "heavy_motor", "projection_active", "rich_excitation",
                                           "setpoint", "soft_joint"));

/// max |arm - one-joint| over every shared column of two runs.
double worst_difference(const flexarm::Result& one, const flexarm::Result& arm) {
    double worst = 0.0;
    EXPECT_EQ(one.trace.size(), arm.trace.size());
    for (std::size_t j = 0; j < one.trace.names.size(); ++j) {
        const auto* b = arm.trace.column(arm_column(one.trace.names[j]) == one.trace.names[j] && one.trace.names[j] != "t" &&
                                                 one.trace.names[j] != "saturated" && one.trace.names[j].rfind("d_", 0) != 0
                                             ? one.trace.names[j] + "_1"
                                             : arm_column(one.trace.names[j]));
        EXPECT_NE(b, nullptr) << one.trace.names[j];
        if (!b) continue;
        for (std::size_t k = 0; k < std::min(b->size(), one.trace.size()); ++k)
            worst = std::max(worst, std::fabs(one.trace.data[j][k] - (*b)[k]));
    }
    return worst;
}

TEST(ArmLoop, OneJointMatchesTheCoreWithOptions) {
    struct Case {
        const char* what;
        void (*set)(Scenario&);
    };
    const Case cases[] = {
        {"transmission damping", [](Scenario& s) { s.plant.joint_damping = 0.4; }},
        {"leakage and disturbance",
         [](Scenario& s) {
             s.adaptation.leakage = 0.5;
             s.adaptation.J_nominal = s.initial.J_hat;
             s.adaptation.b_nominal = s.initial.b_hat;
             s.disturbance.link.constant = 0.05;
             s.disturbance.motor.sine_amplitude = 0.1;
             s.disturbance.motor.sine_frequency = 3.0;
         }},
        {"saturation, freeze", [](Scenario& s) { s.actuator.max_torque = 1.0; }},
        {"feed-forward inner loop", [](Scenario& s) { s.controller.inner_loop = "servo_feedforward"; }},
        {"sampled", [](Scenario& s) { s.controller.sample_period = 10 * s.sim.dt; }},
        {"sampled, delayed, saturated",
         [](Scenario& s) {
             s.controller.sample_period = 4 * s.sim.dt;
             s.controller.delay_samples = 2;
             s.actuator.max_torque = 1.0;
         }},
        {"safety limit", [](Scenario& s) { s.limits.max_velocity = 0.5; }},
        {"encoders", [](Scenario& s) {
             s.sensing.link_counts = 1024;
             s.sensing.motor_counts = 2048;
         }},
        {"sampled, encoders, noise, filtered velocities", [](Scenario& s) {
             s.controller.sample_period = 4 * s.sim.dt;
             s.sensing.link_counts = 4096;
             s.sensing.motor_counts = 4096;
             s.sensing.link_noise = 2e-4;
             s.sensing.motor_noise = 1e-4;
             s.sensing.seed = 7;
             s.sensing.velocity = "filtered_difference";
             s.sensing.velocity_cutoff = 150.0;
         }},
    };
    for (const auto& c : cases) {
        Scenario sc = load("benchmark");
        sc.sim.t_final = 4.0;
        c.set(sc);
        sc.validate();
        const auto one = flexarm::simulate(sc);
        const auto arm = flexarm::simulate(as_arm(sc));
        EXPECT_EQ(one.summary.status, arm.summary.status) << c.what;
        EXPECT_EQ(one.summary.steps, arm.summary.steps) << c.what;
        EXPECT_NEAR(one.summary.rms_error, arm.summary.rms_error, 1e-9) << c.what;
        EXPECT_NEAR(one.summary.saturation_fraction, arm.summary.saturation_fraction, 1e-12) << c.what;
        EXPECT_LE(worst_difference(one, arm), 1e-9) << c.what;
    }
}

Scenario two_link() {
    Scenario sc;
    sc.plant.kind = "flexible_joint";
    sc.arm.urdf = spec("urdf/two_link_planar.urdf");
    sc.arm.stiffness = {800.0, 500.0};
    sc.arm.motor_inertia = {0.4, 0.2};
    sc.arm.motor_damping = {0.05, 0.05};
    sc.arm.joint_damping = {0.3, 0.2};
    sc.arm.initial_q = {0.3, -0.4};
    sc.sim.dt = 1e-4;
    sc.sim.t_final = 0.5;
    return sc;
}

TEST(ArmLoop, EnergyRateOfTheOpenLoopArm) {
    // dE/dt = theta'ᵀ u - q'ᵀ B_l q' - theta'ᵀ B_m theta' - δ'ᵀ D δ' at random states, with dE/dt by
    // central differences of E along the plant's own derivative.
    const flexarm::ArmLoopModel L(two_link());
    flexarm::ArmLoopData d(L);
    const int n = L.n, np = 4 * n;
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u01(-1.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < 50; ++k) {
        VectorXd X = L.initial;
        for (int i = 0; i < np; ++i) X[i] = 1.5 * u01(rng);
        for (int j = 0; j < n; ++j) X[2 * n + j] = X[j] + 0.05 * u01(rng);  // deflections of an elastic joint
        VectorXd u(n);
        for (int j = 0; j < n; ++j) u[j] = 20.0 * u01(rng);
        VectorXd Xd(X.size());
        Xd.setZero();
        flexarm::arm_plant_derivative(L, d, 0.0, X, u, Xd);
        const double h = 1e-6;
        const double rate = (flexarm::arm_energy(L, d, X + h * Xd) - flexarm::arm_energy(L, d, X - h * Xd)) / (2 * h);
        const VectorXd v = X.segment(n, n), thd = X.segment(3 * n, n), dd = thd - v;
        const double power = thd.dot(u) - v.dot(L.B_l.asDiagonal() * v) - thd.dot(L.B_m.asDiagonal() * thd) - dd.dot(L.D.asDiagonal() * dd);
        worst = std::max(worst, std::fabs(rate - power) / (1.0 + std::fabs(power)));
    }
    RecordProperty("worst", flexarm::detail::show(worst));
    EXPECT_LE(worst, 1e-6);
}

TEST(ArmLoop, StartsAtStaticEquilibriumAndTracks) {
    Scenario sc = two_link();
    sc.arm.reference_offset = {0.3, -0.4};
    sc.arm.reference_scale = {0.0, 0.0};  // hold q(0)
    sc.controller.k_pm = 2000.0;
    sc.controller.k_dm = 40.0;
    const auto res = flexarm::simulate(sc);
    ASSERT_TRUE(res.summary.ok());
    EXPECT_LE(res.summary.max_abs_error, 1e-9);  // theta(0) = q(0) + K^-1 g(q(0)) holds it exactly
    sc.arm.reference_scale = {1.0, 0.5};
    sc.sim.t_final = 3.0;
    const auto moving = flexarm::simulate(sc);
    ASSERT_TRUE(moving.summary.ok());
    EXPECT_LT(moving.summary.rms_error, 0.05);
    EXPECT_TRUE(std::isnan(moving.summary.J_hat_final));  // one-joint figures are for n = 1 only
    EXPECT_NE(moving.trace.column("Izz_hat_2"), nullptr);
    EXPECT_NE(moving.trace.column("b_hat_2"), nullptr);
}

template <typename F>
void expect_error(const char* key, F&& change) {
    Scenario sc = two_link();
    change(sc);
    try {
        flexarm::simulate(sc);
        ADD_FAILURE() << "no error for " << key;
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), key) << e.what();
    }
}

TEST(ArmLoop, ErrorsNameTheKey) {
    expect_error("arm.urdf", [](Scenario& s) { s.arm.urdf = ""; });
    expect_error("arm.urdf", [](Scenario& s) { s.arm.urdf = "missing.urdf"; });
    expect_error("arm.stiffness", [](Scenario& s) { s.arm.stiffness = {800.0}; });
    expect_error("arm.motor_inertia", [](Scenario& s) { s.arm.motor_inertia = {}; });
    expect_error("arm.k_pm", [](Scenario& s) { s.arm.k_pm = {1, 2, 3}; });
    expect_error("arm.initial_estimates", [](Scenario& s) { s.arm.initial_estimates = {1.0}; });
    expect_error("arm.estimate_min", [](Scenario& s) {
        s.arm.estimate_min.assign(22, 0.0);
        s.arm.estimate_max.assign(22, -1.0);
    });
    expect_error("sim.dt", [](Scenario& s) { s.sim.dt = 1e-2, s.sim.t_final = 1.0; });
    expect_error("controller.stiffness", [](Scenario& s) { s.controller.stiffness = 10.0; });
    try {
        Scenario sc = two_link();
        sc.arm.stiffness = {800.0};
        flexarm::simulate(sc);
    } catch (const flexarm::ValidationError& e) {
        EXPECT_NE(std::string(e.rule()).find("shoulder, elbow"), std::string::npos) << e.what();  // names the joints
    }
}

TEST(ArmLoop, ShippedUrdfIsFoundByName) {
    Scenario sc = two_link();
    sc.arm.urdf = "two_link_planar.urdf";
    sc.sim.t_final = 0.01;
    EXPECT_TRUE(flexarm::simulate(sc).summary.ok());
}


// ---------------------------------------------------------------------------------------------
// The Lyapunov identity of the n-joint loop along a run (lesson §6 generalised; docs/arm.md):
//   V = ½ sᵀ M(q) s + ½ ãᵀ Γ⁻¹ ã,   V' = -sᵀ (k_s 1 + B_l) s + sᵀ ε_τ,   ε_τ = τ_s - τ_s,d,
// which holds when the projection is inactive and uses sᵀ (M' - 2C) s = 0. V is built from the
// trace (s, the estimates) and M(q) from crba; V' by the formula from the trace's elastic and
// desired torques. Both are compared with the change of V along the run.

Scenario lyapunov_run() {
    Scenario sc = two_link();
    sc.arm.k_pm = {2000.0, 1200.0};
    sc.arm.k_dm = {40.0, 20.0};
    sc.arm.estimate_scale = 0.7;
    sc.arm.reference_offset = {0.3, -0.4};
    sc.arm.estimate_min.assign(22, -1e9);  // a box the run never reaches: projection inactive
    sc.arm.estimate_max.assign(22, 1e9);
    sc.controller.lambda = 4.0;
    sc.controller.k_s = 10.0;
    sc.adaptation.gamma_J = 0.05;
    sc.adaptation.gamma_b = 0.05;
    sc.sim.dt = 1e-4;
    sc.sim.t_final = 2.0;
    return sc;
}

struct LyapunovFigures {
    double worst, scale, change, integral, eps_integral, V0, VT;
};

LyapunovFigures lyapunov_along(const Scenario& sc) {
    const flexarm::ArmLoopModel L(sc);
    flexarm::ArmData dyn(L.arm);
    const auto res = flexarm::simulate_arm(L);
    EXPECT_TRUE(res.summary.ok()) << res.summary.reason;
    const int n = L.n;
    const auto names = flexarm::arm_estimate_names(n);
    VectorXd truth(L.na);
    truth << L.arm.parameters(), L.B_l;
    auto col = [&](const std::string& c) -> const flexarm::Column& { return *res.trace.column(c); };
    const std::size_t N = res.trace.size();
    std::vector<double> V(N), Vdot(N), eps_term(N);
    for (std::size_t k = 0; k < N; ++k) {
        VectorXd q(n), s(n), eps(n), a_tilde(L.na);
        for (int j = 0; j < n; ++j) {
            const std::string i = std::to_string(j + 1);
            q[j] = col("q_" + i)[k];
            s[j] = col("filtered_error_" + i)[k];
            eps[j] = col("elastic_torque_" + i)[k] - col("desired_torque_" + i)[k];
        }
        for (int i = 0; i < L.na; ++i) {
            const double a = col(names[static_cast<std::size_t>(i)])[k];
            EXPECT_LT(std::fabs(a), 1e8);  // the box is never reached: projection inactive
            a_tilde[i] = a - truth[i];
        }
        const Eigen::MatrixXd M = flexarm::mass_matrix(L.arm, dyn, q);
        V[k] = 0.5 * s.dot(M * s) + 0.5 * (a_tilde.array().square() / L.gamma.array()).sum();
        eps_term[k] = s.dot(eps);
        Vdot[k] = -L.k_s * s.squaredNorm() - s.dot(L.B_l.asDiagonal() * s) + eps_term[k];
    }
    const double dt = L.dt;
    LyapunovFigures f{0, 0, V[N - 1] - V[0], 0, 0, V[0], V[N - 1]};
    for (std::size_t k = 1; k + 1 < N; ++k) {
        f.worst = std::max(f.worst, std::fabs((V[k + 1] - V[k - 1]) / (2 * dt) - Vdot[k]));
        f.scale = std::max(f.scale, std::fabs(Vdot[k]));
    }
    for (std::size_t k = 0; k + 1 < N; ++k) {
        f.integral += 0.5 * dt * (Vdot[k] + Vdot[k + 1]);
        f.eps_integral += 0.5 * dt * (eps_term[k] + eps_term[k + 1]);
    }
    return f;
}

TEST(ArmLoop, LyapunovIdentityAlongARun) {
    Scenario sc = lyapunov_run();
    const LyapunovFigures f = lyapunov_along(sc);
    sc.sim.dt *= 0.5;
    const LyapunovFigures h = lyapunov_along(sc);
    RecordProperty("worst_pointwise", flexarm::detail::show(f.worst));
    RecordProperty("worst_pointwise_half_step", flexarm::detail::show(h.worst));
    RecordProperty("scale", flexarm::detail::show(f.scale));
    RecordProperty("change", flexarm::detail::show(f.change));
    RecordProperty("integral", flexarm::detail::show(f.integral));
    // Pointwise, central differences of V against the formula: small, and second order in dt (the
    // residual is the difference quotient's, not the identity's).
    EXPECT_LE(f.worst, 1e-4 * f.scale);
    EXPECT_NEAR(f.worst / h.worst, 4.0, 0.4);
    // V(T) - V(0) = the integral of V' (trapezoid, also O(dt²)).
    EXPECT_NEAR(f.change, f.integral, 1e-5 * f.V0);
    EXPECT_LT(f.VT, f.V0);                                                  // the loop loses V
    EXPECT_GT(std::fabs(f.eps_integral), 1e3 * std::fabs(f.change - f.integral));  // and the check sees the ε_τ term
}

// ---------------------------------------------------------------------------------------------
// Golden vectors of the n-joint profile (spec/golden_core), written by the independent plain-Python
// two-link reference (spec/tools/make_arm_golden.py).

Scenario scenario_of(const nlohmann::json& doc) {
    Scenario sc;
    flexarm::describe(sc, [&](const flexarm::Field& f, auto&& field) {
        using T = std::decay_t<decltype(field)>;
        const nlohmann::json* v = nullptr;
        if (!*f.section) v = doc.contains(f.key) ? &doc[f.key] : nullptr;
        else if (doc.contains(f.section) && doc[f.section].contains(f.key)) v = &doc[f.section][f.key];
        if (!v) return;
        if constexpr (std::is_same_v<T, flexarm::Bounds<double>>) {
            field.min = (*v)[0].get<double>();
            field.max = (*v)[1].get<double>();
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
            if (v->is_number()) field = v->get<double>();
        } else {
            field = v->get<T>();
        }
    });
    sc.validate();
    return sc;
}

TEST(ArmGoldenCore, TwoLinkPlanarReproducesTheReference) {
    const auto golden = read_json("golden_core/two_link_planar.json");
    const double tol_trace = golden["tolerance"]["trace_abs"].get<double>();
    const double tol_summary = golden["tolerance"]["summary_abs"].get<double>();
    const auto res = flexarm::simulate(scenario_of(golden["input"]));
    ASSERT_TRUE(res.summary.ok()) << res.summary.reason;
    EXPECT_EQ(res.summary.steps, golden["summary"]["steps"].get<long long>());
    EXPECT_NEAR(res.summary.rms_error, golden["summary"]["rms_error"].get<double>(), tol_summary);
    EXPECT_NEAR(res.summary.max_abs_error, golden["summary"]["max_abs_error"].get<double>(), tol_summary);
    double worst = 0.0;
    std::size_t rows = 0;
    for (const char* block : {"head", "samples"})
        for (const auto& row : golden[block]) {
            const auto k = row[0].get<std::size_t>();
            for (std::size_t j = 1; j < golden["columns"].size(); ++j) {
                const auto* c = res.trace.column(golden["columns"][j].get<std::string>());
                ASSERT_NE(c, nullptr) << golden["columns"][j];
                worst = std::max(worst, std::fabs((*c)[k] - row[j].get<double>()));
            }
            ++rows;
        }
    RecordProperty("worst_trace_deviation", flexarm::detail::show(worst));
    EXPECT_GT(rows, 300u);
    EXPECT_LE(worst, tol_trace);
}

TEST(ArmLoop, SampledTwoLinkHasALightlyDampedModeAndSaysSo) {
    // docs/arm.md "Sampled control of the two-link arm": the frozen loop's least-damped mode (the
    // independent hand-derived linearisation spec/tools/two_link_modes.py gives the same numbers,
    // python/tests/test_arm.py) loses damping to the zero-order hold; adaptation then drives it
    // unstable at 1 ms, not at 0.4 ms; with the estimates frozen the run at 1 ms tracks.
    Scenario sc = scenario_of(read_json("golden_core/two_link_planar.json")["input"]);
    const flexarm::ArmLoopModel L(sc);
    const auto cont = flexarm::arm_least_damped_mode(L, 0.0);
    EXPECT_GT(cont.damping, 0.0);
    EXPECT_LT(cont.damping, 0.02);
    const auto fine = flexarm::arm_least_damped_mode(L, 1e-6);  // the hold's limit T -> 0 is continuous control
    EXPECT_NEAR(fine.frequency, cont.frequency, 1e-4 * cont.frequency);
    EXPECT_NEAR(fine.damping, cont.damping, 1e-4);
    double previous = cont.damping;
    for (const double T : {2e-4, 4e-4, 6e-4, 8e-4, 1e-3}) {  // the longer the hold, the less damping
        const auto held = flexarm::arm_least_damped_mode(L, T);
        EXPECT_LT(held.damping, previous) << T;
        EXPECT_GT(held.damping, 0.0) << T;  // frozen, the loop is still stable at 1 ms
        previous = held.damping;
    }
    auto run = [&](double T, double gamma) {
        Scenario s = sc;
        s.controller.sample_period = T;
        s.adaptation.gamma_J = s.adaptation.gamma_b = gamma;
        s.validate();
        return flexarm::simulate(s);
    };
    const auto diverged = run(1e-3, sc.adaptation.gamma_J);
    EXPECT_EQ(diverged.summary.status, "diverged");
    EXPECT_NEAR(diverged.summary.stop_time, 4.33, 0.05);
    ASSERT_EQ(diverged.warnings.size(), 1u);
    EXPECT_EQ(diverged.warnings[0].first, "controller.sample_period");
    EXPECT_NE(diverged.warnings[0].second.find("lightly damped mode"), std::string::npos) << diverged.warnings[0].second;
    EXPECT_TRUE(run(1e-3, 0.0).summary.ok());  // the estimates frozen: it tracks
    EXPECT_TRUE(run(4e-4, sc.adaptation.gamma_J).summary.ok());
    EXPECT_TRUE(flexarm::simulate(sc).warnings.empty());  // continuous control: no sampling warning
}

// ---------------------------------------------------------------------------------------------
// Physically consistent estimates (arm.physical_consistency = "pseudo_inertia").

VectorXd body(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
    // Parameters about the frame's origin from the centre-of-mass inertia (parallel axes).
    const Eigen::Matrix3d I = Ic + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    VectorXd p(10);
    p << m, m * c[0], m * c[1], m * c[2], I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
    return p;
}

TEST(ArmConsistency, PseudoInertiaDecidesAndProjects) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.05, 2.0);
    for (int k = 0; k < 200; ++k) {
        // A real body: a box of random sides and mass, rotated, off the origin.
        const double m = pos(rng), a = pos(rng), b = pos(rng), c = pos(rng);
        const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
        const Eigen::Vector3d diag(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12);
        const VectorXd real = body(m, Eigen::Vector3d(u(rng), u(rng), u(rng)), R * diag.asDiagonal() * R.transpose());
        ASSERT_TRUE(flexarm::physically_consistent(real));
        VectorXd same = real;
        EXPECT_FALSE(flexarm::project_physically_consistent(same));
        EXPECT_EQ(same, real);  // inside: untouched
        // Broken bodies: negative mass; inertia about the centre of mass not positive definite;
        // a violated triangle inequality (I_zz > I_xx + I_yy about the centre of mass).
        VectorXd negative = real;
        negative[0] = -0.5 * m;
        VectorXd flat = body(m, Eigen::Vector3d(u(rng), u(rng), u(rng)), Eigen::Vector3d(-0.1, 0.2, 0.3).asDiagonal());
        VectorXd triangle = body(m, Eigen::Vector3d(u(rng), 0, 0), Eigen::Vector3d(0.1, 0.1, 0.5).asDiagonal());
        for (VectorXd* p : {&negative, &triangle, &flat}) {

            EXPECT_FALSE(flexarm::physically_consistent(*p));
            const VectorXd before = *p;
            EXPECT_TRUE(flexarm::project_physically_consistent(*p));
            EXPECT_TRUE(flexarm::physically_consistent(*p));
            EXPECT_GT((*p)[0], 0.0);
            // The inertia about the centre of mass is positive definite.
            const Eigen::Vector3d h((*p)[1], (*p)[2], (*p)[3]);
            Eigen::Matrix3d I;
            I << (*p)[4], (*p)[5], (*p)[7], (*p)[5], (*p)[6], (*p)[8], (*p)[7], (*p)[8], (*p)[9];
            const Eigen::Matrix3d Ic = I - (h.squaredNorm() * Eigen::Matrix3d::Identity() - h * h.transpose()) / (*p)[0];
            EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Ic).eigenvalues()[0], 0.0);
            // The nearest consistent body (Euclidean in p): no real body of the sample above is
            // nearer, and the eigenvalue clip (the Frobenius-nearest in P) is not nearer either.
            EXPECT_LE((*p - before).norm(), (real - before).norm() + 1e-9);
            VectorXd clipped = before;
            {
                const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> e(flexarm::pseudo_inertia(before));
                const Eigen::Matrix4d Q = e.eigenvectors() * e.eigenvalues().cwiseMax(0.0).asDiagonal() * e.eigenvectors().transpose();
                const Eigen::Matrix3d S = Q.topLeftCorner<3, 3>(), I = S.trace() * Eigen::Matrix3d::Identity() - S;
                clipped << Q(3, 3), Q(0, 3), Q(1, 3), Q(2, 3), I(0, 0), I(0, 1), I(1, 1), I(0, 2), I(1, 2), I(2, 2);
            }
            EXPECT_LE((*p - before).norm(), (clipped - before).norm() + 1e-9);
            VectorXd again = *p;
            flexarm::project_physically_consistent(again);
            EXPECT_LE((again - *p).norm(), 1e-9 * (1 + p->norm()));
        }
    }
}

TEST(ArmConsistency, ARunKeepsEveryEstimateConsistent) {
    // With no box beyond the default, adaptation drives some body's estimates out of the consistent
    // set (in the directions planar motion does not excite); the option keeps every sample inside,
    // and the run still tracks.
    Scenario sc = lyapunov_run();
    sc.arm.estimate_min.clear();
    sc.arm.estimate_max.clear();
    sc.adaptation.gamma_J = 0.05;
    sc.adaptation.gamma_b = 0.05;
    sc.sim.dt = 2e-4;
    sc.sim.t_final = 6.0;
    auto worst_body = [&](const flexarm::Result& r) {
        const auto names = flexarm::arm_estimate_names(2);
        double lowest = 1e300;
        for (std::size_t k = 0; k < r.trace.size(); ++k)
            for (int j = 0; j < 2; ++j) {
                VectorXd p(10);
                for (int i = 0; i < 10; ++i) p[i] = (*r.trace.column(names[static_cast<std::size_t>(10 * j + i)]))[k];
                lowest = std::min(lowest, Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(flexarm::pseudo_inertia(p)).eigenvalues()[0]);
            }
        return lowest;
    };
    const auto off = flexarm::simulate(sc);
    ASSERT_TRUE(off.summary.ok()) << off.summary.reason;
    EXPECT_LT(worst_body(off), 0.0);  // without the option the estimates leave the set
    sc.arm.physical_consistency = "pseudo_inertia";
    const auto on = flexarm::simulate(sc);
    ASSERT_TRUE(on.summary.ok()) << on.summary.reason << " at " << on.summary.stop_time;
    EXPECT_GT(worst_body(on), 0.0);
    EXPECT_LT(on.summary.rms_error, 0.05);
    sc.controller.sample_period = 2e-4;  // and sampled (at 0.4 ms and slower this loop diverges, option or not: docs/arm.md)
    const auto sampled = flexarm::simulate(sc);
    ASSERT_TRUE(sampled.summary.ok()) << sampled.summary.reason;
    EXPECT_GT(worst_body(sampled), 0.0);
}

TEST(ArmConsistency, InconsistentInitialEstimatesNameTheKey) {
    expect_error("arm.initial_estimates", [](Scenario& s) {
        s.arm.physical_consistency = "pseudo_inertia";
        s.arm.initial_estimates = {-1, 0, 0, 0, 0.1, 0, 0.1, 0, 0, 0.1, 1, 0, 0, 0, 0.1, 0, 0.1, 0, 0, 0.1, 0.1, 0.1};
    });
    expect_error("arm.physical_consistency", [](Scenario& s) { s.arm.physical_consistency = "yes"; });
}


// ---------------------------------------------------------------------------------------------
// URDF <transmission> elements: Drake's rotor inertia and gear ratio, flexarm's stiffness and
// damping; the scenario's lists win; a missing or invalid value is an error naming the joint.

/// The two-link URDF with `transmissions` inserted before </robot>, written to a temporary file.
std::string urdf_with(const std::string& transmissions, const std::string& tag) {
    std::ifstream in(spec("urdf/two_link_planar.urdf"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto end = text.rfind("</robot>");
    text.insert(end, transmissions);
    const auto path = std::filesystem::temp_directory_path() / "flexarm-arm-tests" / ("transmissions_" + tag + ".urdf");
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
}

std::string transmission(const std::string& joint, const std::string& inner) {
    return "<transmission name=\"t_" + joint + "\"><type>transmission_interface/SimpleTransmission</type><joint name=\"" + joint +
           "\"><hardwareInterface>EffortJointInterface</hardwareInterface></joint><actuator name=\"m_" + joint + "\">" + inner +
           "</actuator></transmission>";
}

TEST(ArmTransmissions, DrakeAndFlexarmTagsGiveTheJointData) {
    Scenario sc = two_link();
    sc.arm.stiffness.clear();
    sc.arm.motor_inertia.clear();
    sc.arm.joint_damping.clear();
    sc.arm.urdf = urdf_with(transmission("shoulder", "<drake:rotor_inertia value=\"4e-5\"/><drake:gear_ratio value=\"100\"/>"
                                                     "<flexarm:stiffness value=\"800\"/><flexarm:motor_damping value=\"0.05\"/>") +
                                transmission("elbow", "<drake:rotor_inertia value=\" 2e-5 \"/><drake:gear_ratio value=\"100\"/>"
                                                      "<flexarm:stiffness value=\"500\"/><flexarm:joint_damping value=\"0.2\"/>"),
                            "good");
    sc.arm.motor_damping.clear();
    const flexarm::ArmLoopModel L(sc);
    EXPECT_DOUBLE_EQ(L.K[0], 800.0);
    EXPECT_DOUBLE_EQ(L.K[1], 500.0);
    EXPECT_NEAR(L.J_m[0], 100.0 * 100.0 * 4e-5, 1e-15);  // N² J_rotor = 0.4
    EXPECT_NEAR(L.J_m[1], 100.0 * 100.0 * 2e-5, 1e-15);
    EXPECT_DOUBLE_EQ(L.B_m[0], 0.05);
    EXPECT_DOUBLE_EQ(L.B_m[1], 0.0);  // absent: the default
    EXPECT_DOUBLE_EQ(L.D[0], 0.0);
    EXPECT_DOUBLE_EQ(L.D[1], 0.2);
    // The same run as the lists give: the transmissions only fill them in.
    Scenario lists = two_link();
    lists.arm.motor_damping = {0.05, 0.0};
    lists.arm.joint_damping = {0.0, 0.2};
    const auto a = flexarm::simulate(sc), b = flexarm::simulate(lists);
    ASSERT_TRUE(a.summary.ok());
    EXPECT_NEAR(a.summary.rms_error, b.summary.rms_error, 1e-12);
    // A scenario list wins over the URDF.
    sc.arm.stiffness = {900.0, 600.0};
    EXPECT_DOUBLE_EQ(flexarm::ArmLoopModel(sc).K[1], 600.0);
}

TEST(ArmTransmissions, MechanicalReductionIsTheGearRatioWhereDrakeGivesNone) {
    // The standard transmission_interface form: <mechanicalReduction>N</mechanicalReduction> in the
    // actuator, or (older URDFs) in the transmission itself; drake:gear_ratio wins where both are given.
    auto model = [](const std::string& transmissions, const std::string& tag, bool lists) {
        Scenario sc = two_link();
        sc.arm.motor_inertia.clear();
        if (lists) sc.arm.motor_inertia = {0.4, 0.2};
        sc.arm.urdf = urdf_with(transmissions, tag);
        return flexarm::ArmLoopModel(sc);
    };
    const std::string elbow_old_form =
        "<transmission name=\"t_elbow\"><type>transmission_interface/SimpleTransmission</type><joint name=\"elbow\"/>"
        "<actuator name=\"m_elbow\"><drake:rotor_inertia value=\"2e-5\"/></actuator><mechanicalReduction> -100 </mechanicalReduction>"
        "</transmission>";
    const auto L = model(transmission("shoulder", "<drake:rotor_inertia value=\"4e-5\"/><mechanicalReduction>100</mechanicalReduction>") +
                             elbow_old_form,
                         "reduction", false);
    EXPECT_NEAR(L.J_m[0], 100.0 * 100.0 * 4e-5, 1e-15);  // N² J_rotor = 0.4
    EXPECT_NEAR(L.J_m[1], 100.0 * 100.0 * 2e-5, 1e-15);  // the sign of N only turns the motor the other way
    const auto tr = flexarm::read_transmissions(urdf_with(elbow_old_form, "reduction_raw"));
    EXPECT_EQ(*tr.at("elbow").mechanical_reduction, -100.0);
    EXPECT_FALSE(tr.at("elbow").gear_ratio.has_value());
    // drake:gear_ratio wins over <mechanicalReduction>.
    const auto both = model(transmission("shoulder", "<drake:rotor_inertia value=\"4e-5\"/><drake:gear_ratio value=\"50\"/>"
                                                     "<mechanicalReduction>100</mechanicalReduction>") +
                                transmission("elbow", "<drake:rotor_inertia value=\"2e-5\"/><mechanicalReduction>100</mechanicalReduction>"),
                            "both", false);
    EXPECT_NEAR(both.J_m[0], 50.0 * 50.0 * 4e-5, 1e-15);
    // A reduction alone (a ROS transmission without motor data) is no error and gives no motor
    // inertia: the scenario's list does; and without it the error names the joint.
    const std::string plain = transmission("shoulder", "<mechanicalReduction>1</mechanicalReduction>") +
                              transmission("elbow", "<mechanicalReduction>160</mechanicalReduction>");
    const auto given = model(plain, "plain", true);
    EXPECT_DOUBLE_EQ(given.J_m[1], 0.2);
    try {
        model(plain, "plain_missing", false);
        ADD_FAILURE() << "no error without motor inertia";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "arm.motor_inertia");
        EXPECT_NE(std::string(e.what()).find("joint 'shoulder' has no motor_inertia"), std::string::npos) << e.what();
    }
    // The run is the one of the lists: the reduction only fills them in.
    Scenario a = two_link(), b = two_link();
    a.arm.motor_inertia.clear();
    a.arm.urdf = urdf_with(transmission("shoulder", "<drake:rotor_inertia value=\"4e-5\"/><mechanicalReduction>100</mechanicalReduction>") +
                               elbow_old_form,
                           "reduction_run");
    const auto ra = flexarm::simulate(a), rb = flexarm::simulate(b);
    ASSERT_TRUE(ra.summary.ok());
    EXPECT_NEAR(ra.summary.rms_error, rb.summary.rms_error, 1e-12);
}

template <typename F>
void expect_transmission_error(const char* key, const std::string& needle, const std::string& transmissions, F&& change) {
    Scenario sc = two_link();
    sc.arm.stiffness.clear();
    sc.arm.motor_inertia.clear();
    sc.arm.urdf = urdf_with(transmissions, std::to_string(std::hash<std::string>{}(transmissions)));
    change(sc);
    try {
        const flexarm::ArmLoopModel L(sc);
        ADD_FAILURE() << "no error for " << transmissions;
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), key) << e.what();
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(ArmTransmissions, EveryMissingOrInvalidValueNamesTheJoint) {
    const std::string full = "<drake:rotor_inertia value=\"4e-5\"/><drake:gear_ratio value=\"100\"/><flexarm:stiffness value=\"800\"/>";
    auto none = [](Scenario&) {};
    // Missing: the elbow has no transmission, and the scenario no list.
    expect_transmission_error("arm.stiffness", "joint 'elbow' has no stiffness", transmission("shoulder", full), none);
    expect_transmission_error("arm.motor_inertia", "joint 'elbow' has no motor_inertia", transmission("shoulder", full),
                              [](Scenario& s) { s.arm.stiffness = {800.0, 500.0}; });
    const std::string elbow = transmission("elbow", full);
    // Invalid values.
    expect_transmission_error("arm.urdf", "joint 'shoulder'", transmission("shoulder", "<drake:rotor_inertia value=\"abc\"/>") + elbow, none);
    expect_transmission_error("arm.urdf", "must be > 0",
                              transmission("shoulder", "<drake:rotor_inertia value=\"-1e-5\"/><drake:gear_ratio value=\"100\"/>") + elbow, none);
    expect_transmission_error("arm.urdf", "must be > 0", transmission("shoulder", "<flexarm:stiffness value=\"0\"/>") + elbow, none);
    expect_transmission_error("arm.urdf", "must be >= 0", transmission("shoulder", "<flexarm:joint_damping value=\"-1\"/>") + elbow, none);
    expect_transmission_error("arm.urdf", "not a finite number", transmission("shoulder", "<drake:gear_ratio value=\"inf\"/>") + elbow, none);
    expect_transmission_error("arm.urdf", "needs a value attribute", transmission("shoulder", "<drake:gear_ratio/>") + elbow, none);
    expect_transmission_error("arm.urdf", "drake:gear_ratio or <mechanicalReduction> is missing",
                              transmission("shoulder", "<drake:rotor_inertia value=\"1e-5\"/>") + elbow,
                              none);
    expect_transmission_error("arm.urdf", "is given twice",
                              transmission("shoulder", "<flexarm:stiffness value=\"1\"/><flexarm:stiffness value=\"2\"/>") + elbow, none);
    // <mechanicalReduction>: a finite nonzero number as its text, once per transmission.
    const std::string rotor = "<drake:rotor_inertia value=\"4e-5\"/><flexarm:stiffness value=\"800\"/>";
    for (const char* bad : {"abc", "nan", "inf", "1e999", "100 rad", "0x"})
        expect_transmission_error("arm.urdf", "joint 'shoulder' (transmission 't_shoulder'): <mechanicalReduction>" + std::string(bad) +
                                                  "</mechanicalReduction> is not a finite number",
                                  transmission("shoulder", rotor + "<mechanicalReduction>" + bad + "</mechanicalReduction>") + elbow, none);
    expect_transmission_error("arm.urdf", "joint 'shoulder' (transmission 't_shoulder'): <mechanicalReduction> must be nonzero",
                              transmission("shoulder", rotor + "<mechanicalReduction>0</mechanicalReduction>") + elbow, none);
    expect_transmission_error("arm.urdf", "joint 'shoulder' (transmission 't_shoulder'): <mechanicalReduction> needs a number",
                              transmission("shoulder", rotor + "<mechanicalReduction/>") + elbow, none);
    expect_transmission_error("arm.urdf", "joint 'elbow' (transmission 't_elbow'): <mechanicalReduction> is given twice",
                              transmission("shoulder", full) +
                                  "<transmission name=\"t_elbow\"><joint name=\"elbow\"/><actuator name=\"m\">" + rotor +
                                  "<mechanicalReduction>100</mechanicalReduction></actuator><mechanicalReduction>100</mechanicalReduction>"
                                  "</transmission>",
                              none);
    expect_transmission_error("arm.urdf", "drake:rotor_inertia is missing",
                              transmission("shoulder", "<drake:gear_ratio value=\"100\"/><mechanicalReduction>100</mechanicalReduction>") + elbow,
                              none);
    // Structure.
    expect_transmission_error("arm.urdf", "joint 'elbow' has two transmissions", elbow + elbow + transmission("shoulder", full), none);
    expect_transmission_error("arm.urdf", "names joint 'wrist'", transmission("wrist", full) + elbow + transmission("shoulder", full), none);
    expect_transmission_error("arm.urdf", "names no joint", "<transmission name=\"lost\"><actuator name=\"m\"/></transmission>", none);
}


// ---- The URDF file checked before the model is built, in the Python tool's words (spec/CLI.md "URDF files").

std::string one_link_text() {
    return "<robot name=\"one\"><link name=\"base\"/><link name=\"link\"><inertial><origin xyz=\"0 0 0\"/>"
           "<mass value=\"1.0\"/><inertia ixx=\"0.2\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.35\"/></inertial></link>"
           "<joint name=\"joint\" type=\"revolute\"><parent link=\"base\"/><child link=\"link\"/><axis xyz=\"0 0 1\"/>"
           "<limit lower=\"-100\" upper=\"100\" effort=\"1\" velocity=\"1\"/></joint></robot>";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    if (at == std::string::npos) ADD_FAILURE() << "no " << from;
    else text.replace(at, from.size(), to);
    return text;
}

Scenario one_link_arm(const std::string& urdf) {
    Scenario sc = two_link();
    sc.arm.urdf = urdf;
    sc.arm.stiffness = {40.0};
    sc.arm.motor_inertia = {0.05};
    sc.arm.motor_damping = {0.05};
    sc.arm.joint_damping = {0.0};
    sc.arm.initial_q = {};
    sc.arm.gravity = 0.0;
    sc.sim.t_final = 0.01;
    return sc;
}

/// The arm.urdf error of a run of `urdf` (a path), with what the run printed on stderr.
std::pair<std::string, std::string> urdf_error(const std::string& urdf) {
    testing::internal::CaptureStderr();
    std::string rule = "no error";
    try {
        flexarm::simulate(one_link_arm(urdf));
    } catch (const flexarm::ValidationError& e) {
        rule = e.key() + ": " + e.rule();
    }
    return {rule, testing::internal::GetCapturedStderr()};
}

std::string urdf_file(const std::string& name, const std::string& text) {
    const auto dir = std::filesystem::temp_directory_path() / "flexarm-arm-tests";
    std::filesystem::create_directories(dir);
    const auto path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
}

TEST(ArmUrdf, InertiasNoRigidBodyHasAreNamedWithTheLinkAndTheRule) {
    const std::string base = one_link_text();
    const std::string inertia = "<inertia ixx=\"0.2\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.35\"/>";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {replaced(base, "<mass value=\"1.0\"/>", "<mass value=\"nan\"/>"), ": link 'link': <mass value> must be finite (got 'nan')"},
        {replaced(base, "<mass value=\"1.0\"/>", "<mass value=\"-1\"/>"), ": link 'link': mass must be >= 0 (got -1)"},
        {replaced(base, "<mass value=\"1.0\"/>", "<mass value=\"0\"/>"), ": link 'link': a mass of 0 needs an inertia of 0 (a massless frame); got ixx=0.2 iyy=0.2 izz=0.35"},
        {replaced(base, "izz=\"0.35\"", "izz=\"0.5\""), ": link 'link': the inertia breaks the triangle inequality ixx + iyy >= izz (0.2 + 0.2 < 0.5); no rigid body has it"},
        {replaced(base, "ixy=\"0\"", "ixy=\"0.3\""), ": link 'link': the inertia must be positive semi-definite"},
        {replaced(base, "ixx=\"0.2\"", "ixx=\"abc\""), ": link 'link': <inertia ixx> must be a number (got 'abc')"},
        {replaced(replaced(base, "<mass value=\"1.0\"/>", "<mass value=\"0\"/>"), inertia,
                  "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>"),
         ": joint 'joint' moves link 'link', which has no mass (a moving joint must carry a mass > 0, or be in arm.locked_joints)"},
        {replaced(base, "name=\"link\"", "name=\"li&#x9;nk\""), ": the link name 'li\\tnk' must not hold control characters"},
        {replaced(base, "</robot>", ""), "' is not well-formed XML: "},
        {"<notrobot/>", "' is not a URDF file (its root element is <notrobot>, not <robot>)"},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const auto path = urdf_file("bad_" + std::to_string(i) + ".urdf", cases[i].first);
        const auto [rule, printed] = urdf_error(path);
        EXPECT_EQ(rule.rfind("arm.urdf: ", 0), 0u) << rule;
        EXPECT_NE(rule.find(cases[i].second), std::string::npos) << rule;
        EXPECT_EQ(rule.find('\n'), std::string::npos) << rule;
        EXPECT_EQ(printed, "") << rule;
    }
    EXPECT_EQ(urdf_error(urdf_file("good.urdf", base)).first, "no error");
}

TEST(ArmUrdf, SpecialFilesTooLargeFilesAndControlCharactersAreRefusedUnread) {
    const auto dir = std::filesystem::temp_directory_path() / "flexarm-arm-tests";
    std::filesystem::create_directories(dir);
    const auto fifo = (dir / "pipe.urdf").string();
    std::filesystem::remove(fifo);
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_EQ(urdf_error(fifo).first, "arm.urdf: '" + fifo + "' must be a regular file (it is a FIFO)");  // without waiting for a writer
    EXPECT_EQ(urdf_error(dir.string()).first, "arm.urdf: '" + dir.string() + "' must be a regular file (it is a folder)");
    const auto big = (dir / "big.urdf").string();
    { std::ofstream(big) << ""; }
    std::filesystem::resize_file(big, (16u << 20) + 1);  // sparse: nothing to read, and nothing is read
    EXPECT_EQ(urdf_error(big).first, "arm.urdf: '" + big + "' is larger than 16,777,216 bytes (16,777,217), the largest URDF file read");
    const auto loop_a = (dir / "loop_a.urdf").string(), loop_b = (dir / "loop_b.urdf").string();
    std::filesystem::remove(loop_a);
    std::filesystem::remove(loop_b);
    std::filesystem::create_symlink(loop_b, loop_a);
    std::filesystem::create_symlink(loop_a, loop_b);
    EXPECT_EQ(urdf_error(loop_a).first, "arm.urdf: cannot read '" + loop_a + "': Too many levels of symbolic links");
    EXPECT_EQ(urdf_error(std::string("one\x01link.urdf")).first, "arm.urdf: must not hold control characters (got '\\x01' in 'one\\x01link.urdf')");
    EXPECT_EQ(urdf_error(std::string("one_link.urdf\0junk", 18)).first.rfind("arm.urdf: must not hold control characters (got '\\x00'", 0), 0u);
}

TEST(ArmUrdf, TheUrdfParsersOutputIsFoldedIntoTheOneErrorLine) {
    const auto path = urdf_file("nochild.urdf", replaced(one_link_text(), "<child link=\"link\"/>", ""));
    const auto [rule, printed] = urdf_error(path);
    EXPECT_NE(rule.find("(the URDF parser: "), std::string::npos) << rule;
    EXPECT_NE(rule.find("missing a parent and/or child link"), std::string::npos) << rule;
    EXPECT_EQ(rule.find('\n'), std::string::npos) << rule;
    EXPECT_EQ(printed, "");
}

TEST(ArmTraceSize, TheArmsRealColumnsAreCountedBeforeTheTraceIsAllocated) {
    Scenario sc = two_link();
    sc.sim.t_final = 400.0;  // 4,000,001 samples: within the sample cap, but of 43 columns
    try {
        flexarm::simulate(sc);
        ADD_FAILURE() << "no error";
    } catch (const flexarm::ValidationError& e) {
        EXPECT_EQ(e.key(), "sim.t_final");
        EXPECT_NE(e.rule().find("the trace would hold 4,000,001 samples of 43 columns (1.38 GB); at most 130,000,013 values"), std::string::npos)
            << e.what();
        EXPECT_NE(e.rule().find("sim.record_every = 3"), std::string::npos) << e.what();
    }
}

// ---------------------------------------------------------------------------------------------
// sim.integrator = dopri5 on the arm (sim/runner.hpp, sim/adaptive.hpp): the two-link planar arm of
// spec/scenarios/core against rk4 at a small step, continuous and sampled, the work and the error
// against the tolerance, and the stop rules on the output grid.

/// The two-link planar scenario (the golden's input) over `t_final` with the given integrator.
Scenario two_link_planar(const std::string& integrator, double dt, double rtol, double t_final = 1.0) {
    Scenario sc = scenario_of(read_json("golden_core/two_link_planar.json")["input"]);
    sc.sim.t_final = t_final;
    sc.sim.integrator = integrator;
    sc.sim.dt = dt;
    sc.sim.rtol = rtol;
    sc.sim.atol = rtol * 1e-3;
    sc.validate();
    return sc;
}

/// max over the final state [q, q', theta, theta', a_hat] (the trace's last row) of |a - b| / (1 + |b|).
double arm_final_difference(const flexarm::Result& a, const flexarm::Result& b) {
    double d = 0.0;
    for (const auto& name : a.trace.names) {
        const bool state = name.rfind("q_", 0) == 0 || name.rfind("theta_", 0) == 0 || name.find("_hat_") != std::string::npos;
        if (!state || name.rfind("q_ref", 0) == 0 || name.find("measured") != std::string::npos) continue;
        const double x = a.trace.column(name)->back(), y = b.trace.column(name)->back();
        d = std::max(d, std::fabs(x - y) / (1.0 + std::fabs(y)));
    }
    return d;
}

TEST(ArmDopri5, ContinuousAgreesWithRk4AtASmallStep) {
    const auto fine = flexarm::simulate(two_link_planar("rk4", 2.5e-5, 1e-6));
    const auto dp = flexarm::simulate(two_link_planar("dopri5", 2e-4, 1e-10));
    ASSERT_TRUE(dp.summary.ok()) << dp.summary.reason;
    ASSERT_TRUE(dp.summary.integration.has_value());
    EXPECT_FALSE(fine.summary.integration.has_value());
    // rk4 at 2.5e-5 is within ~1e-13 of the solution (4th order; 2e-4 is the golden's 1e-9 step)
    const double d = arm_final_difference(dp, fine);
    RecordProperty("final_difference", flexarm::detail::show(d));
    EXPECT_LT(d, 1e-8);
    const auto& t = *dp.trace.column("t");
    ASSERT_EQ(t.size(), 5001u);  // the output grid t_k = k dt
    for (std::size_t k = 0; k < t.size(); k += 7) ASSERT_EQ(t[k], static_cast<double>(k) * 2e-4);
    const auto& q2 = *dp.trace.column("q_2");
    const auto& q2f = *fine.trace.column("q_2");
    for (std::size_t k = 0; k < t.size(); k += 250) EXPECT_NEAR(q2[k], q2f[8 * k], 1e-8) << "sample " << k;
    const auto& fig = *dp.summary.integration;
    EXPECT_EQ(fig.evaluations, 2 + 5001 + 6 * (fig.accepted + fig.rejected));
    EXPECT_GT(dp.summary.arm_first_frequency.value_or(0.0), 0.0);
}

TEST(ArmDopri5, LooserToleranceFewerStepsAndTheErrorFollowsIt) {
    const auto ref = flexarm::simulate(two_link_planar("rk4", 2.5e-5, 1e-6));
    long long previous = 0;
    double previous_error = 0.0;
    for (int e = 4; e <= 10; e += 2) {
        const auto r = flexarm::simulate(two_link_planar("dopri5", 2e-4, std::pow(10.0, -e)));
        ASSERT_TRUE(r.summary.ok()) << r.summary.reason;
        const long long steps = r.summary.integration->accepted;
        const double err = arm_final_difference(r, ref);
        RecordProperty("steps_rtol_1e-" + std::to_string(e), std::to_string(steps));
        RecordProperty("error_rtol_1e-" + std::to_string(e), flexarm::detail::show(err));
        if (e > 4) {
            EXPECT_GT(steps, previous) << "rtol 1e-" << e;  // tighter: more steps
            // 100x tighter: the error 100x smaller, within a factor of 10 either way
            EXPECT_GT(previous_error / err, 10.0) << "rtol 1e-" << e << ": " << previous_error << " then " << err;
            EXPECT_LT(previous_error / err, 1000.0) << "rtol 1e-" << e << ": " << previous_error << " then " << err;
        }
        previous = steps;
        previous_error = err;
    }
}

TEST(ArmDopri5, SampledEndsAStepAtEveryControllerSample) {
    Scenario fine_sc = two_link_planar("rk4", 2.5e-5, 1e-6), dp_sc = two_link_planar("dopri5", 2e-4, 1e-10);
    fine_sc.controller.sample_period = dp_sc.controller.sample_period = 1e-3;
    fine_sc.validate();
    dp_sc.validate();
    const auto fine = flexarm::simulate(fine_sc);
    const auto dp = flexarm::simulate(dp_sc);
    ASSERT_TRUE(dp.summary.ok()) << dp.summary.reason;
    // the held command never changes inside a step: agreement to the tolerance, not to a hold's jump
    const double d = arm_final_difference(dp, fine);
    RecordProperty("final_difference", flexarm::detail::show(d));
    EXPECT_LT(d, 1e-8);
    EXPECT_GE(dp.summary.integration->accepted, 1000);  // at least one step per hold
    const auto& u = *dp.trace.column("motor_torque_1");
    const auto& uf = *fine.trace.column("motor_torque_1");
    for (std::size_t k = 0; k < u.size(); k += 250) EXPECT_NEAR(u[k], uf[8 * k], 1e-6) << "sample " << k;
}

TEST(ArmDopri5, StopRulesStopOnTheGridWithReasonAndTrace) {
    // The velocity rule (the arm starts at rest; its deflection is largest at the start, in static equilibrium)
    for (const double period : {0.0, 1e-3}) {
        Scenario sc = two_link_planar("dopri5", 2e-4, 1e-8);
        sc.controller.sample_period = period;
        const auto free = flexarm::simulate(sc);
        ASSERT_TRUE(free.summary.ok());
        std::vector<double> fastest(free.trace.size(), 0.0);  // max_j max(|q_j'|, |theta_j'|) per sample
        for (const char* c : {"q_dot_1", "q_dot_2", "theta_dot_1", "theta_dot_2"}) {
            const auto& v = *free.trace.column(c);
            for (std::size_t k = 0; k < fastest.size(); ++k) fastest[k] = std::max(fastest[k], std::fabs(v[k]));
        }
        const double limit = 0.9 * *std::max_element(fastest.begin(), fastest.end());
        sc.limits.max_velocity = limit;
        sc.validate();
        const auto stopped = flexarm::simulate(sc);
        EXPECT_EQ(stopped.summary.status, "velocity_limit") << "period " << period;
        EXPECT_NE(stopped.summary.reason.find("limits.max_velocity"), std::string::npos) << stopped.summary.reason;
        std::size_t first = 0;
        while (fastest[first] <= limit) ++first;
        ASSERT_GT(first, 1u);
        EXPECT_EQ(stopped.summary.stop_time, static_cast<double>(first) * 2e-4) << "period " << period;
        ASSERT_EQ(stopped.trace.size(), first) << "period " << period;  // up to the sample before the failing one
        EXPECT_EQ(stopped.trace.column("q_2")->back(), free.trace.column("q_2")->at(first - 1));
        ASSERT_TRUE(stopped.summary.integration.has_value());
    }
}

}  // namespace
