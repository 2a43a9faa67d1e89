// simulate: the canonical grid, stop rules, trace and summary of spec/SEMANTICS.md, for continuous
// and sampled control. SampledRun also lets a caller's own controller (a Python callable, say)
// drive the sampled loop one sample at a time while the plant integrates here.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "../core/parameters.hpp"
#include "../control/registry.hpp"
#include "../core/validate.hpp"
#include "closed_loop.hpp"
#include "recorder.hpp"
#include "rk4.hpp"
#include "runner.hpp"
#include "stability.hpp"
#include "stop_rules.hpp"

namespace flexarm {

namespace detail {

/// (rules, new loop state, its plant part) => the first rule it breaks (non-finite first), or nullptr.
template <typename X>
const char* check_stop(const std::vector<const StopRule*>& rules, const Limits& limits, const LoopModel& L, const X& next,
                       const FlexibleJoint1::State& xp, const char** reason) {
    PlantOutputs y{};
    if (!rules.empty()) y = plant_outputs(L.plant, xp);
    return first_stop(rules, limits, next, &y, 1, reason);
}

}  // namespace detail

/// Continuous control (the golden semantics), with the model's K, the stiffness estimate or backstepping.
inline Result simulate_continuous(const LoopModel& L) {
    const LoopSignals S(L);
    if (L.backstepping_on) {
        JointContinuousLoop<BacksteppingLaw> loop(L, S);
        return run_continuous(loop);
    }
    if (L.estimate_stiffness) {
        JointContinuousLoop<StiffnessEstimatingLaw> loop(L, S);
        return run_continuous(loop);
    }
    JointContinuousLoop<TwoLoopLaw> loop(L, S);
    return run_continuous(loop);
}

/// What an outside controller may report at a sample, recorded in the trace (NaN = not given).
struct ExternalSignals {
    double J_hat{std::nan("")}, b_hat{std::nan("")}, filtered_error{std::nan("")}, desired_torque{std::nan("")};
};

/// Sampled control, one controller sample at a time:
///   while (!run.done()) { m = run.measurement(); r = run.reference_now(); u = law(...); run.advance(u); }
/// advance() records the samples and integrates the plant with the held (and delayed, saturated)
/// command up to the next controller sample, checking the stop rules after every plant step.
class SampledRun {
public:
    using X = LoopModel::State;
    using XP = FlexibleJoint1::State;

    explicit SampledRun(const LoopModel& L) : S_(L), loop_(L, S_), run_(loop_) {}
    SampledRun(const SampledRun&) = delete;
    SampledRun& operator=(const SampledRun&) = delete;

    bool done() const { return run_.done(); }
    double time() const { return run_.time(); }
    /// The measurement at the current controller sample.
    const Measurement& measurement() const { return loop_.meas; }
    /// q_d, q_d', q_d'' at the current controller sample.
    const ReferenceSample& reference_now() const { return loop_.ref; }
    /// The true plant state [q, q', theta, theta'] now.
    const XP& plant_state() const { return run_.state(); }

    /// (commanded u, signals to record) => advances to the next controller sample or the end.
    void advance(double u_cmd, const ExternalSignals& s) {
        ControlOutput c;
        c.filtered_error = s.filtered_error;
        c.desired_torque = s.desired_torque;
        c.motor_torque = u_cmd;
        TwoLoopAdaptive::State a;
        a << s.J_hat, s.b_hat;
        advance(u_cmd, a, c);
    }

    /// (commanded u, estimates in use, controller signals) => as above, for the built-in controller.
    void advance(double u_cmd, const TwoLoopAdaptive::State& a_hat, const ControlOutput& c) {
        loop_.hold(u_cmd, a_hat, c, run_.signals());
        run_.advance();
    }

    /// The trace and summary; call once, after done().
    Result finish() { return run_.finish(); }

private:
    LoopSignals S_;
    JointSampledLoop loop_;
    SampledRunner<JointSampledLoop> run_;
};

/// A sampled run whose law is the caller's (a Python callable, say), for any plant kind: the protocol
/// of SampledRunner with the law outside. At each controller sample the caller reads the measurement
/// the built-in law would see (with its noise, quantisation, delay and filtered velocities) and the
/// reference there, and hands advance() the command (one per joint), held, delayed and saturated as
/// the built-in command is, with the controller signals to record (NaN: not given).
class ExternalRun {
public:
    virtual ~ExternalRun() = default;
    virtual int joints() const = 0;
    /// The estimate columns the caller may record: J_hat, b_hat (one joint, link), the arm's 11 n.
    virtual std::vector<std::string> estimate_names() const = 0;
    virtual bool done() const = 0;
    virtual double time() const = 0;
    /// [q (n), q' (n), theta (n), theta' (n)] as the sensors give them at the current sample.
    virtual std::vector<double> measurement() const = 0;
    /// [q_d (n), q_d' (n), q_d'' (n)] at the current sample.
    virtual std::vector<double> reference() const = 0;
    /// The loop's controller parameters as the core resolved them (name, values): what a law of one's
    /// own may want to know (the arm's per-joint gains and the estimate bounds, say).
    virtual std::vector<std::pair<std::string, std::vector<double>>> parameters() const { return {}; }
    /// (u [n], filtered_error [n], desired_torque [n], estimates [estimate_names()]) => advances to the
    /// next controller sample or the end.
    virtual void advance(const double* u, const double* filtered_error, const double* desired_torque, const double* estimates) = 0;
    /// The trace, summary and warnings; call once, after done().
    virtual Result finish() = 0;
};

/// The one joint's ExternalRun: SampledRun with the scenario's warnings.
class JointExternalRun final : public ExternalRun {
public:
    explicit JointExternalRun(const Scenario& sc) : sc_(sc), model_(sc_), run_(model_) {}
    int joints() const override { return 1; }
    std::vector<std::string> estimate_names() const override { return {"J_hat", "b_hat"}; }
    bool done() const override { return run_.done(); }
    double time() const override { return run_.time(); }
    std::vector<double> measurement() const override {
        const Measurement& m = run_.measurement();
        return {m.q, m.q_dot, m.theta, m.theta_dot};
    }
    std::vector<double> reference() const override {
        const ReferenceSample& r = run_.reference_now();
        return {r.q, r.q_dot, r.q_ddot};
    }
    void advance(const double* u, const double* filtered_error, const double* desired_torque, const double* estimates) override {
        ExternalSignals s;
        s.J_hat = estimates[0];
        s.b_hat = estimates[1];
        s.filtered_error = filtered_error[0];
        s.desired_torque = desired_torque[0];
        run_.advance(u[0], s);
    }
    Result finish() override {
        Result res = run_.finish();
        res.warnings = warnings(sc_);
        return res;
    }

private:
    Scenario sc_;
    LoopModel model_;
    SampledRun run_;
};

/// Sampled control with the built-in controller.
inline Result simulate_sampled(const LoopModel& L) {
    const LoopSignals S(L);
    JointSampledLoop loop(L, S);
    return run_sampled(loop);
}

namespace detail {
template <typename Kind, typename = void>
struct has_advice : std::false_type {};
template <typename Kind>
struct has_advice<Kind, std::void_t<decltype(Kind::advice(std::declval<const LoopModel&>()))>> : std::true_type {};
}  // namespace detail

/// (loop) => the run of a registered controller kind's law (control/registry.hpp), continuous or
/// sampled, with the step-size check of its own linearised loop and the kind's advice.
template <typename Kind>
inline Result simulate_with_law(const LoopModel& L) {
    using Law = typename Kind::template Law<LoopModel>;
    const LoopSignals S(L);
    Result res;
    if (L.sampled()) {
        JointSampledLoopWith<Law> loop(L, S);
        res = run_sampled(loop);
    } else {
        JointContinuousLoop<Law> loop(L, S);
        res = run_continuous(loop);
        res.warnings = step_stability_warnings<Law>(L);
    }
    if constexpr (detail::has_advice<Kind>::value)
        for (auto& w : Kind::advice(L)) res.warnings.push_back(std::move(w));
    return res;
}

namespace detail {
template <typename Kind, typename = void>
struct has_law : std::false_type {};
template <typename Kind>
struct has_law<Kind, std::void_t<typename Kind::template Law<LoopModel>>> : std::true_type {};

/// (loop, controller.kind) => the run of that kind's law, when a registered kind of that name has one.
template <std::size_t I = 0>
inline bool simulate_registered(const LoopModel& L, const std::string& kind, Result& res) {
    if constexpr (I == std::tuple_size_v<ControllerKinds>) {
        return false;
    } else {
        using Kind = std::tuple_element_t<I, ControllerKinds>;
        if constexpr (has_law<Kind>::value)
            if (kind == Kind::name) {
                res = simulate_with_law<Kind>(L);
                return true;
            }
        return simulate_registered<I + 1>(L, kind, res);
    }
}

template <std::size_t I, typename F>
inline bool visit_registered_law(const LoopModel& L, F&& f) {
    if constexpr (I == std::tuple_size_v<ControllerKinds>) {
        return false;
    } else {
        using Kind = std::tuple_element_t<I, ControllerKinds>;
        if constexpr (has_law<Kind>::value)
            if (L.controller_settings.kind == Kind::name) {
                f(typename Kind::template Law<LoopModel>{L});
                return true;
            }
        return visit_registered_law<I + 1>(L, f);
    }
}
}  // namespace detail

/// (loop, f) => f(law) with the law of the loop's controller.kind when the registry gives it one
/// (control/registry.hpp), else with the lesson's law and the model's K (TwoLoopLaw).
template <typename F>
inline void with_joint_law(const LoopModel& L, F&& f) {
    if (!detail::visit_registered_law<0>(L, f)) f(TwoLoopLaw{L});
}

#ifdef FLEXARM_WITH_PINOCCHIO
/// The n-joint arm (plant.kind = "flexible_joint"), compiled in cpp/pinocchio (flexarm_pinocchio).
Result simulate_arm(const Scenario& sc);
/// The arm's sampled loop under a law of the caller's (cpp/pinocchio/src/arm_loop.cpp).
std::unique_ptr<ExternalRun> arm_external_run(const Scenario& sc);
#else
/// A program built without the arm may be handed it when it runs: the Python package's _core is
/// compiled without Pinocchio, and its module _pinocchio (built with the arm, maybe later) sets
/// this to its simulate_arm when it is imported, so adding the arm does not recompile the core.
using ArmSimulator = Result (*)(const Scenario&);
inline ArmSimulator& arm_simulator() {
    static ArmSimulator f = nullptr;
    return f;
}
#endif

/// The flexible link (plant.kind = "flexible_link"): sim/flexible_link_loop.hpp. A FLEXARM_COMPILED_CORE
/// program links its one compiled copy (cpp/src/compiled_core.cpp; in the Python package a translation
/// unit of its own, compiled beside the rest of the core).
#ifdef FLEXARM_COMPILED_CORE
Result simulate_flexible_link(const Scenario& sc);
#else
inline Result simulate_flexible_link(const Scenario& sc);
#endif

namespace detail {
/// The body of simulate(); header-only programs inline it, FLEXARM_COMPILED_CORE ones call the one copy.
inline Result simulate_scenario(const Scenario& sc) {
    if (sc.plant.kind == "flexible_link") return simulate_flexible_link(sc);
    if (sc.plant.kind == "flexible_joint") {
#ifdef FLEXARM_WITH_PINOCCHIO
        return simulate_arm(sc);
#else
        if (ArmSimulator f = arm_simulator()) return f(sc);
        throw ValidationError("plant.kind", "flexible_joint needs flexarm built with Pinocchio (cmake -DFLEXARM_WITH_PINOCCHIO=ON; scripts/setup.sh pinocchio)");
#endif
    }
    const LoopModel L(sc);
    Result res;
    if (sc.controller.kind != TwoLoopAdaptiveKind::name && simulate_registered(L, sc.controller.kind, res)) {
        auto own = std::move(res.warnings);
        res.warnings = warnings(sc);
        for (auto& w : own) res.warnings.push_back(std::move(w));
        return res;
    }
    res = L.sampled() ? simulate_sampled(L) : simulate_continuous(L);
    res.warnings = warnings(sc);
    if (!L.backstepping_on)  // the step check linearises the lesson's servo loop
        for (auto& w : step_stability_warnings(L)) res.warnings.push_back(std::move(w));
    return res;
}
}  // namespace detail

#ifdef FLEXARM_COMPILED_CORE
/// Runs a validated scenario (continuous or sampled, as the scenario says); compiled once, in
/// cpp/src/compiled_core.cpp (the CMake target flexarm_compiled).
Result simulate(const Scenario& sc);
#else
/// Runs a validated scenario (continuous or sampled, as the scenario says).
inline Result simulate(const Scenario& sc) { return detail::simulate_scenario(sc); }
#endif

}  // namespace flexarm

#include "flexible_link_loop.hpp"
