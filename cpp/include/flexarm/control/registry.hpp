// The registry of controller kinds: every choice of controller.kind declared once, with its
// description, the keys it adds to [controller], its cross-field rules and its law. The
// description table (core/describe.hpp) takes controller.kind's choices, its description and the
// kinds' keys from here, validate() their rules, the schema's x-rules their rule texts, and
// simulate() (sim/simulate.hpp) the law of every kind that has one (the default,
// two_loop_adaptive, runs its own loops there).
//
// A kind is a struct with
//   static constexpr const char* name, doc;        the choice and its sentence in the description
//   static std::vector<ControllerKeyRow> keys();    its own number keys (fields of ControllerParameters)
//   static std::vector<const char*> rules();        its cross-field rules, as the schema states them
//   static void check(const Scenario&);             those rules (throws ValidationError naming the key)
//   template <class Loop> using Law = ...;          its law on the one-joint loops (optional)
// and a new controller is its header, one entry in ControllerKinds below, and its fields in
// ControllerParameters (core/parameters.hpp).
#pragma once

#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "../core/error.hpp"
#include "../core/field.hpp"
#include "../core/parameters.hpp"
#include "composite.hpp"

namespace flexarm {

/// controller.kind = "two_loop_adaptive", the default: the lesson's law (control/two_loop_adaptive.hpp,
/// backstepping.hpp, stiffness_estimator.hpp); its keys are the common rows of the table.
struct TwoLoopAdaptiveKind {
    static constexpr const char* name = "two_loop_adaptive";
    static constexpr const char* doc = "two_loop_adaptive is the lesson's adaptive outer loop with a motor-side servo (section 5)";
    static std::vector<ControllerKeyRow> keys() { return {}; }
    static std::vector<const char*> rules() { return {}; }
    static void check(const Scenario& sc) {
        if (sc.adaptation.stiffness == "estimate") {
            if (sc.plant.kind != "flexible_joint_1")
                throw ValidationError("adaptation.stiffness", "estimate is for the one-joint plant (plant.kind = flexible_joint_1)");
            if (sc.controller.sample_period > 0.0)
                throw ValidationError("adaptation.stiffness", "estimate needs continuous control (controller.sample_period = 0)");
        }
        if (sc.controller.inner_loop == "backstepping") {
            const char* key = "controller.inner_loop";
            if (sc.plant.kind != "flexible_joint_1") throw ValidationError(key, "backstepping is for the one-joint plant (plant.kind = flexible_joint_1)");
            if (sc.controller.sample_period > 0.0) throw ValidationError(key, "backstepping needs continuous control (controller.sample_period = 0)");
            if (sc.adaptation.stiffness != "known") throw ValidationError(key, "backstepping needs the known stiffness (adaptation.stiffness = known)");
            if (sc.adaptation.leakage != 0.0) throw ValidationError(key, "backstepping's update laws have no leakage (adaptation.leakage = 0)");
            if (!(sc.initial.J_hat > 0.0)) throw ValidationError("initial.J_hat", "must be > 0 with backstepping (rho_hat starts at 1/J_hat)");
        }
    }
};

/// Every controller kind, the default first.
using ControllerKinds = std::tuple<TwoLoopAdaptiveKind, CompositeKind>;

/// What the description table and validate() know of one kind.
struct ControllerKindInfo {
    std::string name, doc;
    std::vector<ControllerKeyRow> keys;
    std::vector<const char*> rules;
    void (*check)(const Scenario&);
};

/// The registry's kinds, in ControllerKinds' order.
inline const std::vector<ControllerKindInfo>& controller_kinds() {
    static const std::vector<ControllerKindInfo> kinds = std::apply(
        [](auto... k) {
            return std::vector<ControllerKindInfo>{
                ControllerKindInfo{decltype(k)::name, decltype(k)::doc, decltype(k)::keys(), decltype(k)::rules(), &decltype(k)::check}...};
        },
        ControllerKinds{});
    return kinds;
}

/// controller.kind's choices, '|'-separated (Field::choices).
inline const char* controller_kind_choices() {
    static const std::string s = [] {
        std::string out;
        for (const auto& k : controller_kinds()) out += (out.empty() ? "" : "|") + k.name;
        return out;
    }();
    return s.c_str();
}

/// controller.kind's description: one sentence per kind.
inline const char* controller_kind_doc() {
    static const std::string s = [] {
        std::string out = "Controller: ";
        for (std::size_t i = 0; i < controller_kinds().size(); ++i) out += (i ? "; " : "") + controller_kinds()[i].doc;
        return out + ".";
    }();
    return s.c_str();
}

/// (scenario) => its controller kind's rules (ValidationError naming the key); controller.kind itself
/// was checked against the choices before.
inline void check_controller_kind(const Scenario& sc) {
    for (const auto& k : controller_kinds())
        if (k.name == sc.controller.kind) k.check(sc);
}

}  // namespace flexarm
