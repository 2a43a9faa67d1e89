// Validated parameters of the one-joint flexible-joint benchmark (lesson §4, §5, §10).
// Units are SI; every field's range is spec/schema/scenario.schema.json's.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace flexarm {

/// Raised by validate(): `key` is the dotted scenario key, `rule` the rule it breaks.
class ValidationError : public std::invalid_argument {
public:
    ValidationError(std::string key, std::string rule)
        : std::invalid_argument(key + ": " + rule), key_(std::move(key)), rule_(std::move(rule)) {}
    const std::string& key() const noexcept { return key_; }
    const std::string& rule() const noexcept { return rule_; }

private:
    std::string key_, rule_;
};

/// Plant: J_l q'' + b_l q' = tau_s,  J_m theta'' + b_m theta' + tau_s = u,  tau_s = K (theta - q).
struct PlantParameters {
    double link_inertia{0.35};   ///< J_l [kg·m²], > 0
    double link_damping{0.08};   ///< b_l [N·m·s/rad], >= 0
    double motor_inertia{0.05};  ///< J_m [kg·m²], > 0
    double motor_damping{0.03};  ///< b_m [N·m·s/rad], >= 0
    double stiffness{40.0};      ///< K [N·m/rad], > 0
};

/// Outer loop and motor servo gains.
struct Gains {
    double lambda{3.0};  ///< [1/s] s = e' + lambda e, > 0
    double k_s{5.0};     ///< [N·m·s/rad] desired-torque gain on s, > 0
    double k_pm{120.0};  ///< [N·m/rad] servo gain on theta - theta_d, > 0
    double k_dm{4.0};    ///< [N·m·s/rad] servo gain on theta' - q_dot_r, >= 0
};

/// Update laws J_hat' = -gamma_J q_ddot_r s, b_hat' = -gamma_b q_dot_r s, projected onto bounds.
struct AdaptationParameters {
    double gamma_J{0.40};
    double gamma_b{0.15};
    double J_min{0.05}, J_max{2.0};  ///< [kg·m²], 0 < min <= max
    double b_min{0.0}, b_max{2.0};   ///< [N·m·s/rad], 0 <= min <= max
};

/// q_d(t) = offset + sum_i amplitudes[i] sin(frequencies[i] t + phases[i]).
struct ReferenceParameters {
    std::vector<double> amplitudes{0.5, 0.2};   ///< [rad]
    std::vector<double> frequencies{1.2, 0.4};  ///< [rad/s], >= 0, same size as amplitudes
    std::vector<double> phases{};               ///< [rad], empty (all zero) or same size
    double offset{0.0};                         ///< [rad]
};

/// Initial condition: [q, q', theta, theta'] and the two estimates.
struct InitialCondition {
    std::array<double, 4> state{0.0, 0.0, 0.0, 0.0};
    double J_hat{0.18};
    double b_hat{0.02};
};

struct SimSettings {
    double dt{5.0e-4};          ///< [s] RK4 step
    double t_final{12.0};       ///< [s] t_final/dt must be an integer
    double max_deflection{0.0}; ///< [rad] |theta - q| safety limit, 0 = off
};

/// Dominant elastic frequency omega_e = sqrt(K (1/J_m + 1/J_l)) [rad/s] (lesson §9, problem 1).
inline double elastic_frequency(const PlantParameters& p) {
    return std::sqrt(p.stiffness * (1.0 / p.motor_inertia + 1.0 / p.link_inertia));
}

/// Largest step the scenario accepts: 20 steps per elastic period.
inline double max_step(const PlantParameters& p) {
    return 2.0 * 3.14159265358979323846 / (20.0 * elastic_frequency(p));
}

constexpr long long kMaxSteps = 50000000;

/// A complete scenario. Construct, then call validate() once; the simulator trusts it after that.
struct Scenario {
    std::string name{"benchmark"};
    PlantParameters plant{};
    Gains controller{};
    AdaptationParameters adaptation{};
    InitialCondition initial{};
    ReferenceParameters reference{};
    SimSettings sim{};

    /// N = round(t_final / dt).
    long long steps() const { return std::llround(sim.t_final / sim.dt); }

    /// Throws ValidationError naming the first key that breaks a rule of the schema.
    void validate() const;
};

namespace detail {
inline std::string show(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
}
inline void finite(const std::string& key, double v) {
    if (!std::isfinite(v)) throw ValidationError(key, "must be a finite number (got " + show(v) + ")");
}
inline void positive(const std::string& key, double v) {
    finite(key, v);
    if (!(v > 0.0)) throw ValidationError(key, "must be > 0 (got " + show(v) + ")");
}
inline void nonnegative(const std::string& key, double v) {
    finite(key, v);
    if (!(v >= 0.0)) throw ValidationError(key, "must be >= 0 (got " + show(v) + ")");
}
inline void interval(const std::string& key, double lo, double hi, bool strict_lo) {
    finite(key, lo);
    finite(key, hi);
    if (strict_lo && !(lo > 0.0)) throw ValidationError(key, "min must be > 0 (got " + show(lo) + ")");
    if (!strict_lo && !(lo >= 0.0)) throw ValidationError(key, "min must be >= 0 (got " + show(lo) + ")");
    if (lo > hi) throw ValidationError(key, "min must be <= max (got [" + show(lo) + ", " + show(hi) + "])");
}
inline void inside(const std::string& key, double v, double lo, double hi, const std::string& bounds) {
    finite(key, v);
    if (v < lo || v > hi) throw ValidationError(key, "must lie in " + bounds + " = [" + show(lo) + ", " + show(hi) + "] (got " + show(v) + ")");
}
}  // namespace detail

inline void Scenario::validate() const {
    using namespace detail;
    if (name.empty()) throw ValidationError("name", "must be a non-empty string of letters, digits, '_', '.', '-'");
    if (name[0] == '.' || name[0] == '-')
        throw ValidationError("name", "must start with a letter, digit or '_' (got '" + name + "')");
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
        if (!ok) throw ValidationError("name", "must contain only letters, digits, '_', '.', '-' (got '" + name + "')");
    }
    positive("plant.link_inertia", plant.link_inertia);
    nonnegative("plant.link_damping", plant.link_damping);
    positive("plant.motor_inertia", plant.motor_inertia);
    nonnegative("plant.motor_damping", plant.motor_damping);
    positive("plant.stiffness", plant.stiffness);
    positive("controller.lambda", controller.lambda);
    positive("controller.k_s", controller.k_s);
    positive("controller.k_pm", controller.k_pm);
    nonnegative("controller.k_dm", controller.k_dm);
    nonnegative("adaptation.gamma_J", adaptation.gamma_J);
    nonnegative("adaptation.gamma_b", adaptation.gamma_b);
    interval("adaptation.J_bounds", adaptation.J_min, adaptation.J_max, true);
    interval("adaptation.b_bounds", adaptation.b_min, adaptation.b_max, false);
    inside("initial.J_hat", initial.J_hat, adaptation.J_min, adaptation.J_max, "adaptation.J_bounds");
    inside("initial.b_hat", initial.b_hat, adaptation.b_min, adaptation.b_max, "adaptation.b_bounds");
    for (double v : initial.state) finite("initial.state", v);
    const auto n = reference.amplitudes.size();
    for (double v : reference.amplitudes) finite("reference.amplitudes", v);
    if (reference.frequencies.size() != n)
        throw ValidationError("reference.frequencies", "must have the same length as reference.amplitudes (" + std::to_string(n) + ")");
    for (double v : reference.frequencies) nonnegative("reference.frequencies", v);
    if (!reference.phases.empty() && reference.phases.size() != n)
        throw ValidationError("reference.phases", "must be empty or have the same length as reference.amplitudes (" + std::to_string(n) + ")");
    for (double v : reference.phases) finite("reference.phases", v);
    finite("reference.offset", reference.offset);
    positive("sim.dt", sim.dt);
    positive("sim.t_final", sim.t_final);
    const double ratio = sim.t_final / sim.dt;
    if (!(ratio <= static_cast<double>(kMaxSteps)))
        throw ValidationError("sim.t_final", "t_final/dt must be at most " + std::to_string(kMaxSteps) + " steps (got " + show(ratio) + ")");
    const long long n_steps = steps();
    if (n_steps < 1 || std::fabs(static_cast<double>(n_steps) * sim.dt - sim.t_final) > 1e-9 * sim.t_final)
        throw ValidationError("sim.t_final", "t_final/dt must be an integer (got " + show(ratio) + ")");
    const double h_max = max_step(plant);
    if (sim.dt > h_max)
        throw ValidationError("sim.dt", "must resolve the elastic mode: dt <= 2*pi/(20*omega_e) = " + show(h_max) +
                                            " s for omega_e = " + show(elastic_frequency(plant)) + " rad/s (got " + show(sim.dt) + ")");
    nonnegative("limits.max_deflection", sim.max_deflection);
    if (sim.max_deflection > 0.0 && std::fabs(initial.state[2] - initial.state[0]) > sim.max_deflection)
        throw ValidationError("limits.max_deflection", "is exceeded by initial.state (|theta - q| = " +
                                                           show(std::fabs(initial.state[2] - initial.state[0])) + ")");
}

}  // namespace flexarm
