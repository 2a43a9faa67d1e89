// simulate: the canonical grid, stop rules, trace and summary of spec/SEMANTICS.md, for continuous
// and sampled control. SampledRun also lets a caller's own controller (a Python callable, say)
// drive the sampled loop one sample at a time while the plant integrates here.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../core/parameters.hpp"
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

/// Sampled control with the built-in controller.
inline Result simulate_sampled(const LoopModel& L) {
    const LoopSignals S(L);
    JointSampledLoop loop(L, S);
    return run_sampled(loop);
}

#ifdef FLEXARM_WITH_PINOCCHIO
/// The n-joint arm (plant.kind = "flexible_joint"), compiled in cpp/pinocchio (flexarm_pinocchio).
Result simulate_arm(const Scenario& sc);
#endif

/// The flexible link (plant.kind = "flexible_link"): sim/flexible_link_loop.hpp.
inline Result simulate_flexible_link(const Scenario& sc);

namespace detail {
/// The body of simulate(); header-only programs inline it, FLEXARM_COMPILED_CORE ones call the one copy.
inline Result simulate_scenario(const Scenario& sc) {
    if (sc.plant.kind == "flexible_link") return simulate_flexible_link(sc);
    if (sc.plant.kind == "flexible_joint") {
#ifdef FLEXARM_WITH_PINOCCHIO
        return simulate_arm(sc);
#else
        throw ValidationError("plant.kind", "flexible_joint needs flexarm built with Pinocchio (cmake -DFLEXARM_WITH_PINOCCHIO=ON; scripts/setup.sh pinocchio)");
#endif
    }
    const LoopModel L(sc);
    Result res = L.sampled() ? simulate_sampled(L) : simulate_continuous(L);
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
