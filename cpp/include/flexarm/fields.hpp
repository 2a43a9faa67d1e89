// One list of the scenario's keys and the summary's figures, for every adapter that converts them
// (Python bindings, the JSON command line, the Octave/MATLAB backends): a new key is added here once.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

#include "parameters.hpp"
#include "simulate.hpp"

namespace flexarm {

/// A [min, max] pair of the schema (adaptation.J_bounds, adaptation.b_bounds).
template <typename D>
struct BoundsRef {
    D& min;
    D& max;
};

template <typename T>
struct is_bounds : std::false_type {};
template <typename D>
struct is_bounds<BoundsRef<D>> : std::true_type {};

/// Calls `visit(section, key, field)` for every key of spec/schema/scenario.schema.json except
/// `name` and `description`, in schema order. `field` is a double& (number), a BoundsRef
/// ([min, max]), a std::vector<double>& (list) or a std::array<double, 4>& (initial.state);
/// const when `sc` is.
template <typename S, typename Visitor>
void visit_scenario_fields(S& sc, Visitor&& visit) {
    static_assert(std::is_same_v<std::remove_const_t<S>, Scenario>, "visit_scenario_fields takes a Scenario");
    using D = std::conditional_t<std::is_const_v<S>, const double, double>;
    visit("plant", "link_inertia", sc.plant.link_inertia);
    visit("plant", "link_damping", sc.plant.link_damping);
    visit("plant", "motor_inertia", sc.plant.motor_inertia);
    visit("plant", "motor_damping", sc.plant.motor_damping);
    visit("plant", "stiffness", sc.plant.stiffness);
    visit("controller", "lambda", sc.controller.lambda);
    visit("controller", "k_s", sc.controller.k_s);
    visit("controller", "k_pm", sc.controller.k_pm);
    visit("controller", "k_dm", sc.controller.k_dm);
    visit("adaptation", "gamma_J", sc.adaptation.gamma_J);
    visit("adaptation", "gamma_b", sc.adaptation.gamma_b);
    visit("adaptation", "J_bounds", BoundsRef<D>{sc.adaptation.J_min, sc.adaptation.J_max});
    visit("adaptation", "b_bounds", BoundsRef<D>{sc.adaptation.b_min, sc.adaptation.b_max});
    visit("initial", "J_hat", sc.initial.J_hat);
    visit("initial", "b_hat", sc.initial.b_hat);
    visit("initial", "state", sc.initial.state);
    visit("reference", "amplitudes", sc.reference.amplitudes);
    visit("reference", "frequencies", sc.reference.frequencies);
    visit("reference", "phases", sc.reference.phases);
    visit("reference", "offset", sc.reference.offset);
    visit("sim", "dt", sc.sim.dt);
    visit("sim", "t_final", sc.sim.t_final);
    visit("limits", "max_deflection", sc.sim.max_deflection);
}

/// Fills every field of `sc` from a complete source: `number(section, key)` returns a double,
/// `list(section, key)` a std::vector<double>. A [min, max] pair or initial.state of the wrong
/// length throws ValidationError naming the key.
template <typename Number, typename List>
void assign_scenario_fields(Scenario& sc, Number&& number, List&& list) {
    visit_scenario_fields(sc, [&](const char* section, const char* key, auto&& field) {
        using T = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<T, double>) {
            field = number(section, key);
        } else {
            std::vector<double> v = list(section, key);
            constexpr std::size_t want = is_bounds<T>::value ? 2 : (std::is_same_v<T, std::array<double, 4>> ? 4 : 0);
            if (want && v.size() != want)
                throw ValidationError(std::string(section) + "." + key,
                                      "must have " + std::to_string(want) + " entries (got " + std::to_string(v.size()) + ")");
            if constexpr (is_bounds<T>::value) {
                field.min = v[0];
                field.max = v[1];
            } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
                for (std::size_t i = 0; i < 4; ++i) field[i] = v[i];
            } else {
                field = std::move(v);
            }
        }
    });
}

/// Calls `visit(name, value)` for every figure of summary.json (spec/SEMANTICS.md "Outputs"), in
/// order: value is a std::string (status, reason), a long long (steps) or a double.
template <typename Visitor>
void visit_summary_fields(const Summary& s, Visitor&& visit) {
    visit("status", std::string(to_string(s.status)));
    visit("reason", s.reason);
    visit("stop_time", s.stop_time);
    visit("steps", s.steps);
    visit("rms_error", s.rms_error);
    visit("max_abs_error", s.max_abs_error);
    visit("J_hat_final", s.J_hat_final);
    visit("b_hat_final", s.b_hat_final);
    visit("q_final", s.q_final);
    visit("q_dot_final", s.q_dot_final);
    visit("theta_final", s.theta_final);
    visit("theta_dot_final", s.theta_dot_final);
}

}  // namespace flexarm
