// Scenario::validate(): the per-key rules of the description table, then the cross-field rules
// (kCrossFieldRules, in that order, with controller.kind's own among them). Also the advisory warnings of a valid scenario.
#pragma once

#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "describe.hpp"
#include "error.hpp"
#include "parameters.hpp"

namespace flexarm {

/// Dominant elastic frequency omega_e = sqrt(K (1/J_m + 1/J_l)) [rad/s] (lesson §9, problem 1).
inline double elastic_frequency(const PlantParameters& p) {
    return std::sqrt(p.stiffness * (1.0 / p.motor_inertia + 1.0 / p.link_inertia));
}

/// Largest step the scenario accepts: 20 steps per elastic period [s].
inline double max_step(const PlantParameters& p) { return 2.0 * 3.14159265358979323846 / (20.0 * elastic_frequency(p)); }

inline long long Scenario::steps() const { return std::llround(sim.t_final / sim.dt); }

inline long long Scenario::steps_per_sample() const {
    return controller.sample_period > 0.0 ? std::llround(controller.sample_period / sim.dt) : 0;
}

namespace detail {

inline std::string dotted(const Field& f) { return *f.section ? std::string(f.section) + "." + f.key : std::string(f.key); }

inline void check_number(const std::string& key, Rule rule, double v, const char* what = "") {
    if (!std::isfinite(v)) throw ValidationError(key, std::string(what) + "must be a finite number (got " + show(v) + ")");
    if (rule == Rule::positive && !(v > 0.0)) throw ValidationError(key, std::string(what) + "must be > 0 (got " + show(v) + ")");
    if (rule == Rule::nonnegative && !(v >= 0.0)) throw ValidationError(key, std::string(what) + "must be >= 0 (got " + show(v) + ")");
}

inline bool is_choice(const char* choices, const std::string& s) {
    const std::string all = std::string("|") + choices + "|";
    return !s.empty() && s.find('|') == std::string::npos && all.find("|" + s + "|") != std::string::npos;
}

inline std::string list_choices(const char* choices) {
    std::string out = choices;
    for (auto& c : out)
        if (c == '|') c = ',';
    std::string spaced;
    for (char c : out) spaced += (c == ',') ? std::string(", ") : std::string(1, c);
    return spaced;
}

/// The rule of one table row.
struct FieldChecker {
    template <typename T>
    void operator()(const Field& f, const T& value) const {
        const std::string key = dotted(f);
        if constexpr (std::is_same_v<T, double>) {
            check_number(key, f.rule, value);
        } else if constexpr (std::is_same_v<T, long long>) {
            if (f.rule == Rule::positive && value < 1) throw ValidationError(key, "must be >= 1 (got " + std::to_string(value) + ")");
            if (f.rule == Rule::nonnegative && value < 0) throw ValidationError(key, "must be >= 0 (got " + std::to_string(value) + ")");
            if (value > (1LL << 53) || value < -(1LL << 53))
                throw ValidationError(key, "must be an integer of magnitude at most 2^53 (got " + std::to_string(value) + ")");
        } else if constexpr (std::is_same_v<T, std::string>) {
            if (f.kind == Kind::choice && !is_choice(f.choices, value))
                throw ValidationError(key, "must be one of " + list_choices(f.choices) + " (got '" + value + "')");
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
            if (value) check_number(key, f.rule, *value);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
            for (double v : value) check_number(key, f.rule, v, "entries ");
        } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
            for (double v : value) check_number(key, Rule::any, v);
        } else {  // Bounds
            check_number(key, Rule::any, value.min);
            check_number(key, Rule::any, value.max);
            if (f.rule == Rule::positive && !(value.min > 0.0)) throw ValidationError(key, "min must be > 0 (got " + show(value.min) + ")");
            if (f.rule == Rule::nonnegative && !(value.min >= 0.0)) throw ValidationError(key, "min must be >= 0 (got " + show(value.min) + ")");
            if (value.min > value.max)
                throw ValidationError(key, "min must be <= max (got [" + show(value.min) + ", " + show(value.max) + "])");
        }
    }
};

inline void inside(const std::string& key, double v, double lo, double hi, const std::string& bounds) {
    if (v < lo || v > hi)
        throw ValidationError(key, "must lie in " + bounds + " = [" + show(lo) + ", " + show(hi) + "] (got " + show(v) + ")");
}

/// Whether `a` is a whole multiple of `b` within a relative 1e-9.
inline bool whole_multiple(double a, double b) {
    const double n = std::llround(a / b);
    return n >= 1 && std::fabs(n * b - a) <= 1e-9 * a;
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
    describe(*this, FieldChecker{});

    inside("initial.J_hat", initial.J_hat, adaptation.J_min, adaptation.J_max, "adaptation.J_bounds");
    inside("initial.b_hat", initial.b_hat, adaptation.b_min, adaptation.b_max, "adaptation.b_bounds");
    const auto n = reference.amplitudes.size();
    if (reference.frequencies.size() != n)
        throw ValidationError("reference.frequencies", "must have the same length as reference.amplitudes (" + std::to_string(n) + ")");
    if (!reference.phases.empty() && reference.phases.size() != n)
        throw ValidationError("reference.phases", "must be empty or have the same length as reference.amplitudes (" + std::to_string(n) + ")");

    const double ratio = sim.t_final / sim.dt;
    if (!(ratio <= static_cast<double>(kMaxSteps)))
        throw ValidationError("sim.t_final", "t_final/dt must be at most " + std::to_string(kMaxSteps) + " steps (got " + show(ratio) + ")");
    const long long n_steps = steps();
    if (n_steps < 1 || std::fabs(static_cast<double>(n_steps) * sim.dt - sim.t_final) > 1e-9 * sim.t_final)
        throw ValidationError("sim.t_final", "t_final/dt must be an integer (got " + show(ratio) + ")");
    // Rows the trace keeps: t_0, t_e, t_2e, ... and t_N (e = sim.record_every).
    const long long every = sim.record_every;
    const long long rows = n_steps / every + 1 + (n_steps % every != 0 ? 1 : 0);
    if (rows > kMaxSamples)
        throw ValidationError("sim.t_final", "the trace would hold " + std::to_string(rows) + " samples (about " +
                                                 std::to_string(rows * 13 * 8 / 1000000) + " MB); at most " +
                                                 std::to_string(kMaxSamples) +
                                                 " are recorded: shorten sim.t_final, raise sim.dt or keep every k-th sample with sim.record_every = " +
                                                 std::to_string((n_steps + kMaxSamples - 3) / (kMaxSamples - 2)));
    const double h_max = max_step(plant);
    if (sim.dt > h_max)
        throw ValidationError("sim.dt", "must resolve the elastic mode: dt <= 2*pi/(20*omega_e) = " + show(h_max) +
                                            " s for omega_e = " + show(elastic_frequency(plant)) + " rad/s (got " + show(sim.dt) + ")");
    const double d0 = std::fabs(initial.state[2] - initial.state[0]);
    if (limits.max_deflection > 0.0 && d0 > limits.max_deflection)
        throw ValidationError("limits.max_deflection", "is exceeded by initial.state (|theta - q| = " + show(d0) + ")");

    if (!(sim.rtol < 1.0)) throw ValidationError("sim.rtol", "must be < 1 (got " + show(sim.rtol) + ")");

    check_controller_kind(*this);  // the rules of controller.kind (control/registry.hpp)
    const double T = controller.sample_period;
    if (T > 0.0) {
        if (!whole_multiple(T, sim.dt))
            throw ValidationError("controller.sample_period", "must be a whole multiple of sim.dt = " + show(sim.dt) + " (got " + show(T) + ")");
        if (T > sim.t_final * (1.0 + 1e-9))
            throw ValidationError("controller.sample_period", "must be at most sim.t_final = " + show(sim.t_final) + " (got " + show(T) + ")");
    } else {
        const char* why = "needs controller.sample_period > 0 (sampled control)";
        if (controller.delay_samples > 0) throw ValidationError("controller.delay_samples", why);
        if (sensing.link_noise > 0.0) throw ValidationError("sensing.link_noise", why);
        if (sensing.motor_noise > 0.0) throw ValidationError("sensing.motor_noise", why);
        if (sensing.velocity != "exact") throw ValidationError("sensing.velocity", why);
    }
}

/// A valid scenario's advisory findings: (key, message). Nothing here stops a run.
inline std::vector<std::pair<std::string, std::string>> warnings(const Scenario& sc) {
    std::vector<std::pair<std::string, std::string>> out;
    const double w = elastic_frequency(sc.plant);
    const double T = sc.controller.sample_period;
    if (T > 0.0 && T > 2.0 * 3.14159265358979323846 / (10.0 * w))
        out.emplace_back("controller.sample_period",
                         "samples the elastic mode fewer than 10 times a period (omega_e = " + detail::show(w) +
                             " rad/s, period " + detail::show(2.0 * 3.14159265358979323846 / w) + " s): the inner loop cannot be fast relative to it");
    return out;
}

}  // namespace flexarm
