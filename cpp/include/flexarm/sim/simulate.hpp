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

/// The recorder's running figures a one-joint summary needs (over every sample, whatever the stride).
struct SummaryTracks {
    std::size_t error, elastic_torque, saturated, deflection;
};

/// Tracks error, elastic_torque, saturated and |theta - q| in `rec`.
inline SummaryTracks track_summary(Recorder& rec, const SignalLayout& layout) {
    return {rec.track(layout, "error"), rec.track(layout, "elastic_torque"), rec.track(layout, "saturated"),
            rec.track_difference(layout, "theta", "q")};
}

/// Peaks, saturation share and RMS from the recorder's figures; the final figures from the trace's
/// last row (always kept).
inline void finish_summary(Summary& sm, const Recorder& rec, const SummaryTracks& k, const Trace& tr, long long last) {
    const double samples = static_cast<double>(rec.samples());
    const ColumnFigures& e = rec.figures(k.error);
    sm.steps = last;
    sm.rms_error = std::sqrt(e.sum_sq / samples);
    sm.max_abs_error = e.max_abs;
    sm.peak_deflection = rec.max_difference(k.deflection);
    sm.peak_elastic_torque = rec.figures(k.elastic_torque).max_abs;
    if (tr.column("saturated")) sm.saturation_fraction = rec.figures(k.saturated).sum / samples;
    const auto row = tr.size() - 1;
    sm.q_final = (*tr.column("q"))[row];
    sm.q_dot_final = (*tr.column("q_dot"))[row];
    sm.theta_final = (*tr.column("theta"))[row];
    sm.theta_dot_final = (*tr.column("theta_dot"))[row];
    sm.J_hat_final = (*tr.column("J_hat"))[row];
    sm.b_hat_final = (*tr.column("b_hat"))[row];
}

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

    explicit SampledRun(const LoopModel& L)
        : L_(L), S_(L), rec_(S_.layout, static_cast<std::size_t>(L.steps + 1), L.record_every),
          tracks_(detail::track_summary(rec_, S_.layout)), sig_(S_.layout.size(), 0.0),
          rules_(active_stop_rules(L.limits)), sensor_data_(L.sensor), queue_(static_cast<std::size_t>(L.delay + 1), 0.0),
          xp_(L.initial.template head<4>()) {
        res_.summary.stop_time = static_cast<double>(L.steps) * L.dt;
        sample();
    }

    bool done() const { return finished_; }
    double time() const { return static_cast<double>(k_) * L_.dt; }
    /// The measurement at the current controller sample.
    const Measurement& measurement() const { return meas_; }
    /// q_d, q_d', q_d'' at the current controller sample.
    const ReferenceSample& reference_now() const { return ref_; }
    /// The true plant state [q, q', theta, theta'] now.
    const XP& plant_state() const { return xp_; }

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
        S_.controller.write(a_hat, c, sig_.data());
        // Delay line: the command of sample j acts from sample j + delay on; zero before.
        queue_[head_] = u_cmd;
        head_ = (head_ + 1) % queue_.size();
        const double u_delayed = queue_[head_];  // the oldest entry: delay samples ago
        applied_ = apply_actuator(L_.actuator, u_delayed);
        sat_ = saturates(L_.actuator, u_delayed) ? 1.0 : 0.0;
        S_.put(S_.applied_torque, applied_, sig_.data());
        S_.put(S_.saturated, sat_, sig_.data());
        const long long m = L_.steps_per_sample;
        for (long long i = 0; i < m && !finished_; ++i) step();
        if (!finished_) sample();
    }

    /// The trace and summary; call once, after done().
    Result finish() {
        res_.trace = rec_.finish(static_cast<std::size_t>(last_ + 1));
        detail::finish_summary(res_.summary, rec_, tracks_, res_.trace, last_);
        return std::move(res_);
    }

private:
    /// Measures and reads the reference at the current sample k_ (a controller sample).
    void sample() {
        ref_ = reference(L_.reference, time());
        meas_ = measure_sampled(L_.sensor, sensor_data_, xp_, L_.sample_period);
        S_.write_measurement(meas_, sig_.data());
    }

    /// Records sample k_ and integrates one plant step; sets finished_ at t_N or on a stop.
    void record_now() {
        const double t = time();
        const ReferenceSample r = reference(L_.reference, t);
        sig_[S_.t] = t;
        sig_[S_.q_ref] = r.q;
        sig_[S_.error] = xp_[0] - r.q;
        S_.plant.write(plant_outputs(L_.plant, xp_), sig_.data());
        if (L_.disturbed) {
            const PlantInput in = disturbance_input(L_, t, applied_);
            S_.put(S_.d_link, in.d_link, sig_.data());
            S_.put(S_.d_motor, in.d_motor, sig_.data());
        }
        rec_.record(static_cast<std::size_t>(k_), sig_.data());
    }

    void step() {
        record_now();
        if (k_ == L_.steps) {
            finished_ = true;
            last_ = k_;
            return;
        }
        const double t = time();
        auto f = [&](int, double ts, const XP& xs, XP& xd) { plant_derivative(L_.plant, xs, disturbance_input(L_, ts, applied_), xd); };
        rk4_step(f, t, xp_, L_.dt, w_, next_);
        const char* reason = nullptr;
        if (const char* status = detail::check_stop(rules_, L_.limits, L_, next_, next_, &reason)) {
            res_.summary.status = status;
            res_.summary.reason = reason;
            res_.summary.stop_time = static_cast<double>(k_ + 1) * L_.dt;
            finished_ = true;
            last_ = k_;
            return;
        }
        xp_ = next_;
        ++k_;
        if (k_ == L_.steps && L_.steps % L_.steps_per_sample != 0) {  // t_N between samples: record and end
            record_now();
            finished_ = true;
            last_ = k_;
        }
    }

    const LoopModel& L_;
    LoopSignals S_;
    Recorder rec_;
    detail::SummaryTracks tracks_;
    std::vector<double> sig_;
    std::vector<const StopRule*> rules_;
    SensorData sensor_data_;
    std::vector<double> queue_;
    std::size_t head_{0};
    XP xp_, next_;
    Rk4Data<XP> w_;
    long long k_{0}, last_{0};
    bool finished_{false};
    double applied_{0.0}, sat_{0.0};
    Measurement meas_{};
    ReferenceSample ref_{};
    Result res_;
};

/// Sampled control with the built-in controller.
inline Result simulate_sampled(const LoopModel& L) {
    SampledRun run(L);
    TwoLoopAdaptive::State a_hat = L.initial.template tail<2>();
    ControlOutput c;
    while (!run.done()) {
        control(L.controller, run.reference_now(), run.measurement(), a_hat, c);
        const bool frozen = L.controller.freeze_on_saturation && saturates(L.actuator, c.motor_torque);
        const TwoLoopAdaptive::State used = a_hat;
        if (!frozen) sampled_update(L.controller, a_hat, c.rate, L.sample_period);
        run.advance(c.motor_torque, used, c);
    }
    return run.finish();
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
