// The one runner: run_continuous<Loop> and run_sampled<Loop> own the grid t_k = k dt, the stepping,
// recording (record_every), the stop rules, the divergence stop (the trace kept up to the last finite
// sample) and the common summary (spec/SEMANTICS.md). A loop supplies its state, derivative,
// controller sample, signals and summary extras:
//
//   every loop:       Timing timing(); const SignalLayout& layout(); SummaryColumns summary_columns();
//                     int joints(); void stop_outputs(x, PlantOutputs* y /* joints() entries */);
//                     optionally bool finite() /* false: the run diverges (checked before the stop rules) */;
//                     void track(Recorder&); void finish(Summary&, const Recorder&, const Trace&, long long last)
//   continuous:       using State; State initial(); void begin_sample(k);
//                     void derivative(stage, t, x, xdot, double* sig /* signals at (t, x) when given */);
//                     void post_step(State& next); void write_sample(t, x, sig)
//   sampled:          using PlantState; PlantState plant_initial(); void measure(t, x, sig);
//                     void control(t, x, sig) /* the built-in law: command, update, hold */;
//                     void plant_derivative(stage, t, x, xdot) /* under the held command */; void write_sample(t, x, sig)
//
// With sim.integrator = "dopri5" (Timing::integrator; sim/adaptive.hpp) the same loops run error-controlled:
// derivative() and plant_derivative() are called with stage = kAnyStage at any t (stage 0 at t_k for the
// signals of sample k, after begin_sample(k)), post_step() after every accepted step and on every grid
// state, the grid states t_k = k dt come from the dense output, and a controller sample ends a step.
//
// A host that owns the clock (an FMU) steps the same loops with HostContinuous and HostSampled (at the
// end of this file); HostContinuous also asks a continuous loop for write_sample_any(t, x, sig), the
// signals of a state off the grid.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "../core/parameters.hpp"
#include "adaptive.hpp"
#include "recorder.hpp"
#include "rk4.hpp"
#include "stop_rules.hpp"

namespace flexarm {

/// The figures of one run (spec/SEMANTICS.md "Outputs"), plus the core-v2 extras.
struct Summary {
    std::string status{"ok"};  ///< "ok", "diverged", or a stop rule's status
    std::string reason{};
    double stop_time{0.0};  ///< t of the failing sample, or t_N [s]
    long long steps{0};     ///< samples - 1
    double rms_error{0.0}, max_abs_error{0.0};
    double J_hat_final{0.0}, b_hat_final{0.0};
    double q_final{0.0}, q_dot_final{0.0}, theta_final{0.0}, theta_dot_final{0.0};
    double peak_deflection{0.0};      ///< max |theta - q| over the samples [rad]
    double peak_elastic_torque{0.0};  ///< max |tau_s| over the samples [N·m]
    double saturation_fraction{0.0};  ///< share of the samples whose command saturated
    /// plant.kind = "flexible_link" only (sim/flexible_link_loop.hpp): the link's own figures.
    struct Link {
        double first_frequency{0.0};  ///< lowest non-zero frequency of the simulated link on its hub [rad/s]
        double composite_index{0.0};  ///< J_c = the sum of the four terms below
        double cost_error{0.0};       ///< int Q_q e^2 dt (trapezoid over every sample)
        double cost_modal{0.0};       ///< int eta^T Q_eta eta dt
        double cost_modal_rate{0.0};  ///< int eta'^T Q_d eta' dt
        double cost_effort{0.0};      ///< int R u^2 dt, u the applied hub torque
        double peak_tip_deflection{0.0};  ///< max |w(L)| [m]
        double omitted_energy_peak{0.0};  ///< max over the samples of the energy of the modes above link.design_modes [J]
        double omitted_energy_mean{0.0};  ///< its mean over the samples [J]
        bool payload{false};              ///< link.payload = estimate: the two figures below are reported
        double tip_mass_hat_final{0.0};   ///< m_hat at the end [kg]
        double tip_mass_error{0.0};       ///< m_hat at the end - plant.tip_mass [kg]
    };
    std::optional<Link> link;
    /// plant.kind = "flexible_joint" only: the arm's lowest elastic mode at q0, links and motors free, without
    /// gravity's stiffness (ArmLoopModel::elastic_modes) [rad/s].
    std::optional<double> arm_first_frequency;
    /// sim.integrator = "dopri5" only: the step-size history.
    std::optional<IntegrationFigures> integration;
    bool ok() const { return status == "ok"; }
};

struct Result {
    Trace trace;
    Summary summary;
    std::vector<std::pair<std::string, std::string>> warnings;  ///< (key, message), see warnings()
};

/// The grid and limits of a run.
struct Timing {
    double dt;                   ///< [s]
    long long steps;             ///< N
    long long record_every;      ///< the trace keeps every this-th sample and the last
    long long steps_per_sample;  ///< m; 0 = continuous
    Limits limits;
    IntegratorSettings integrator{};  ///< rk4 at dt, or dopri5 with dt the output grid
};

/// The stage a derivative is asked for under dopri5: any t, not one of RK4's t_k, t_k + dt/2, t_k + dt.
inline constexpr int kAnyStage = -1;

/// sim.integrator, sim.rtol, sim.atol => the runner's settings.
inline IntegratorSettings integrator_settings(const SimSettings& s) { return {s.integrator == "dopri5", s.rtol, s.atol}; }

/// The trace columns the common summary reads, one entry per joint in the per-joint lists. The final
/// figures (q_final, ..., b_hat_final) are those of the one joint, or not a number with several.
struct SummaryColumns {
    std::vector<std::string> error, elastic_torque, q, q_dot, theta, theta_dot;
    std::string J_hat, b_hat, saturated;
    /// The one-joint profile's names.
    static SummaryColumns profile() {
        return {{"error"}, {"elastic_torque"}, {"q"}, {"q_dot"}, {"theta"}, {"theta_dot"}, "J_hat", "b_hat", "saturated"};
    }
};

/// (rules, limits, new state, its plant outputs y[joints] when rules are active) => the first rule it
/// breaks (a non-finite entry first, then each rule over the joints in turn), or nullptr.
template <typename X>
const char* first_stop(const std::vector<const StopRule*>& rules, const Limits& limits, const X& next, const PlantOutputs* y,
                       int joints, const char** reason) {
    for (int i = 0; i < next.size(); ++i)
        if (!std::isfinite(next[i])) {
            *reason = "non-finite state";
            return "diverged";
        }
    for (const StopRule* r : rules)
        for (int j = 0; j < joints; ++j)
            if (r->violated(limits, y[j])) {
                *reason = r->reason;
                return r->status;
            }
    return nullptr;
}

namespace detail {

/// The recorder's running figures of the common summary (over every sample, whatever the stride).
struct CommonTracks {
    SummaryColumns columns;
    std::vector<std::size_t> error, elastic_torque, deflection;
    std::size_t saturated{0};
    bool has_saturated{false};
};

inline CommonTracks track_common(Recorder& rec, const SignalLayout& layout, SummaryColumns columns) {
    CommonTracks k;
    for (std::size_t j = 0; j < columns.error.size(); ++j) {
        k.error.push_back(rec.track(layout, columns.error[j]));
        k.elastic_torque.push_back(rec.track(layout, columns.elastic_torque[j]));
        k.deflection.push_back(rec.track_difference(layout, columns.theta[j], columns.q[j]));
    }
    k.has_saturated = layout.find(columns.saturated) < layout.size();
    if (k.has_saturated) k.saturated = rec.track(layout, columns.saturated);
    k.columns = std::move(columns);
    return k;
}

/// RMS over every sample and joint, peaks, saturation share; the final figures from the trace's last
/// row (always kept).
inline void finish_common(Summary& sm, const Recorder& rec, const CommonTracks& k, const Trace& tr, long long last) {
    const std::size_t n = k.error.size();
    const double samples = static_cast<double>(rec.samples());
    double sum_sq = 0.0, max_abs = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
        const ColumnFigures& e = rec.figures(k.error[j]);
        sum_sq += e.sum_sq;
        max_abs = std::max(max_abs, e.max_abs);
        sm.peak_deflection = std::max(sm.peak_deflection, rec.max_difference(k.deflection[j]));
        sm.peak_elastic_torque = std::max(sm.peak_elastic_torque, rec.figures(k.elastic_torque[j]).max_abs);
    }
    sm.steps = last;
    sm.rms_error = std::sqrt(sum_sq / (samples * static_cast<double>(n)));
    sm.max_abs_error = max_abs;
    if (k.has_saturated) sm.saturation_fraction = rec.figures(k.saturated).sum / samples;
    const auto row = tr.size() - 1;
    auto final_of = [&](const std::string& name) { return n == 1 ? (*tr.column(name))[row] : std::numeric_limits<double>::quiet_NaN(); };
    const SummaryColumns& c = k.columns;
    sm.q_final = final_of(c.q[0]);
    sm.q_dot_final = final_of(c.q_dot[0]);
    sm.theta_final = final_of(c.theta[0]);
    sm.theta_dot_final = final_of(c.theta_dot[0]);
    sm.J_hat_final = final_of(c.J_hat);
    sm.b_hat_final = final_of(c.b_hat);
}

/// Whether the loop has its own finiteness check, `bool finite()` (what the state leaves out: the
/// arm's estimates under sampled control, say); a loop that fails it diverges.
template <typename Loop, typename = void>
struct has_finite_check : std::false_type {};
template <typename Loop>
struct has_finite_check<Loop, std::void_t<decltype(bool(std::declval<const Loop&>().finite()))>> : std::true_type {};

/// The stop rules of a loop, in the runner's order: the loop's own finiteness check, a non-finite
/// state entry, then each active rule over the joints.
template <typename Loop>
struct StopCheck {
    Limits limits;
    std::vector<const StopRule*> rules;
    std::vector<PlantOutputs> outputs;

    StopCheck(const Loop& l, const Limits& lim) : limits(lim), rules(active_stop_rules(lim)), outputs(static_cast<std::size_t>(l.joints())) {}
    /// (loop, new state) => the status of the first rule it breaks (its reason in *reason), or nullptr.
    template <typename X>
    const char* operator()(Loop& loop, const X& next, const char** reason) {
        if (!rules.empty()) loop.stop_outputs(next, outputs.data());
        if constexpr (has_finite_check<Loop>::value)
            if (!loop.finite()) {
                *reason = "non-finite state";
                return "diverged";
            }
        return first_stop(rules, limits, next, outputs.data(), loop.joints(), reason);
    }
};

/// What both runners share: the recorder, the signal buffer, the stop rules and the result.
template <typename Loop>
struct RunBase {
    Loop& loop;
    Timing timing;
    Recorder rec;
    CommonTracks tracks;
    std::vector<double> sig;
    StopCheck<Loop> check;
    Result res;
    long long last;

    explicit RunBase(Loop& l)
        : loop(l), timing(l.timing()), rec(l.layout(), static_cast<std::size_t>(timing.steps + 1), timing.record_every),
          tracks(track_common(rec, l.layout(), l.summary_columns())), sig(l.layout().size(), 0.0), check(l, timing.limits),
          last(timing.steps) {
        loop.track(rec);
        res.summary.stop_time = static_cast<double>(timing.steps) * timing.dt;
    }
    double time(long long k) const { return static_cast<double>(k) * timing.dt; }
    /// (k, state after step k) => true, with the status set, when it breaks a rule: the run ends at sample k.
    template <typename X>
    bool stops(long long k, const X& next) {
        const char* reason = nullptr;
        const char* status = check(loop, next, &reason);
        if (!status) return false;
        res.summary.status = status;
        res.summary.reason = reason;
        res.summary.stop_time = time(k + 1);
        last = k;
        return true;
    }
    /// The integrator gave up between sample k and k + 1 (dopri5's step-size floor): the run ends at sample k.
    void fail(long long k, const std::string& reason) {
        res.summary.status = "diverged";
        res.summary.reason = reason;
        res.summary.stop_time = time(k + 1);
        last = k;
    }
    Result finish() {
        res.trace = rec.finish(static_cast<std::size_t>(last + 1));
        finish_common(res.summary, rec, tracks, res.trace, last);
        loop.finish(res.summary, rec, res.trace, last);
        return std::move(res);
    }
};

template <typename X>
void size_like(Rk4Data<X>& w, const X& x) {
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(x.size());
}

template <typename X>
bool differs(const X& a, const X& b) {
    return (a.array() != b.array()).any();
}

/// run_continuous under dopri5: steps of the integrator's choosing, the grid samples from its dense
/// output (each sample's signals from one evaluation at (t_k, x_k)), the stop rules on the grid.
template <typename Loop>
Result run_continuous_adaptive(RunBase<Loop>& run) {
    using X = typename Loop::State;
    Loop& loop = run.loop;
    const long long n = run.timing.steps;
    double* sig = run.sig.data();
    X xk = loop.initial(), xdot = xk, before = xk;
    Dopri5<X> ig(run.timing.integrator, run.time(n), xk);
    ig.start(0.0, xk);
    auto f = [&](double t, const X& xs, X& xd) { loop.derivative(kAnyStage, t, xs, xd, nullptr); };
    auto sample = [&](long long k) {
        const double t = run.time(k);
        loop.begin_sample(k);
        loop.derivative(0, t, xk, xdot, sig);
        ig.count_evaluations(1);
        loop.write_sample(t, xk, sig);
        run.rec.record(static_cast<std::size_t>(k), sig);
    };
    bool stopped = false;
    for (long long k = 0; k < n && !stopped; ++k) {
        sample(k);
        const double tk = run.time(k + 1);
        while (ig.t() < tk) {
            if (!ig.step(f, run.time(n))) {
                run.fail(k, ig.failure());
                stopped = true;
                break;
            }
            before = ig.x();
            loop.post_step(ig.x());
            if (differs(before, ig.x())) ig.state_changed();
        }
        if (stopped) break;
        if (ig.t() == tk) {
            xk = ig.x();
        } else {
            ig.interpolate(tk, xk);
            loop.post_step(xk);
        }
        stopped = run.stops(k, xk);
    }
    if (!stopped) sample(n);
    run.res.summary.integration = ig.figures();
    return run.finish();
}

}  // namespace detail

/// Continuous control: the loop's derivative (controller in every RK4 stage) integrated at dt over
/// the grid. All memory is allocated before the first step.
template <typename Loop>
Result run_continuous(Loop& loop) {
    using X = typename Loop::State;
    detail::RunBase<Loop> run(loop);
    if (run.timing.integrator.adaptive) return detail::run_continuous_adaptive(run);
    const long long n = run.timing.steps;
    const double dt = run.timing.dt;
    double* sig = run.sig.data();
    Rk4Data<X> w;
    X x = loop.initial(), next = x;
    detail::size_like(w, x);
    auto f = [&](int stage, double t, const X& xs, X& xdot) { loop.derivative(stage, t, xs, xdot, stage == 0 ? sig : nullptr); };
    bool stopped = false;
    for (long long k = 0; k < n; ++k) {
        const double t = run.time(k);
        loop.begin_sample(k);
        rk4_step(f, t, x, dt, w, next);
        loop.post_step(next);
        loop.write_sample(t, x, sig);
        run.rec.record(static_cast<std::size_t>(k), sig);
        if ((stopped = run.stops(k, next))) break;
        if constexpr (X::SizeAtCompileTime == Eigen::Dynamic)
            x.swap(next);
        else
            x = next;
    }
    if (!stopped) {  // the last sample's controller signals need one more evaluation at (t_N, x_N)
        const double t = run.time(n);
        loop.begin_sample(n);
        loop.derivative(0, t, x, w.k1, sig);
        loop.write_sample(t, x, sig);
        run.rec.record(static_cast<std::size_t>(n), sig);
    }
    return run.finish();
}

/// Sampled control, one controller sample at a time:
///   while (!run.done()) { /* the law at run.time(), on what loop.measure() saw */ ...; run.advance(); }
/// The loop's measure() runs at every controller sample; advance() records the samples and integrates
/// the plant under the held command up to the next controller sample (or t_N), checking the stop rules
/// after every plant step.
template <typename Loop>
class SampledRunner {
public:
    using X = typename Loop::PlantState;

    explicit SampledRunner(Loop& loop) : run_(loop), x_(loop.plant_initial()), next_(x_) {
        detail::size_like(w_, x_);
        if (run_.timing.integrator.adaptive) ig_.emplace(run_.timing.integrator, run_.time(run_.timing.steps), x_);
        loop.measure(0.0, x_, run_.sig.data());
    }

    bool done() const { return finished_; }
    double time() const { return run_.time(k_); }
    const X& state() const { return x_; }
    double* signals() { return run_.sig.data(); }

    /// Records sample k, k + 1, ... integrating between, up to the next controller sample (measured
    /// there), t_N or a stop.
    void advance() {
        Loop& loop = run_.loop;
        const long long n = run_.timing.steps, m = run_.timing.steps_per_sample;
        double* sig = run_.sig.data();
        auto f = [&](int stage, double t, const X& xs, X& xdot) { loop.plant_derivative(stage, t, xs, xdot); };
        // dopri5: the held command changed, so the step restarts here and ends at the next sample
        const double t_hold = run_.time(std::min(n, (k_ / m + 1) * m));
        auto g = [&](double t, const X& xs, X& xdot) { loop.plant_derivative(kAnyStage, t, xs, xdot); };
        if (ig_) ig_->start(time(), x_);
        do {
            const double t = time();
            loop.write_sample(t, x_, sig);
            run_.rec.record(static_cast<std::size_t>(k_), sig);
            if (k_ == n) {
                finished_ = true;
                return;
            }
            if (!ig_) {
                rk4_step(f, t, x_, run_.timing.dt, w_, next_);
            } else if (!adaptive_to(g, time(k_ + 1), t_hold)) {
                run_.fail(k_, ig_->failure());
                finished_ = true;
                return;
            }
            if (run_.stops(k_, next_)) {
                finished_ = true;
                return;
            }
            x_.swap(next_);
            ++k_;
        } while (k_ % m != 0);
        loop.measure(time(), x_, sig);
    }

    /// The trace and summary; call once, after done().
    Result finish() {
        if (ig_) run_.res.summary.integration = ig_->figures();
        return run_.finish();
    }

private:
    double time(long long k) const { return run_.time(k); }
    /// dopri5: steps (ending at t_hold at the latest) until t_k is reached; next_ = x(t_k).
    template <typename G>
    bool adaptive_to(G& g, double tk, double t_hold) {
        while (ig_->t() < tk)
            if (!ig_->step(g, t_hold)) return false;
        if (ig_->t() == tk)
            next_ = ig_->x();
        else
            ig_->interpolate(tk, next_);
        return true;
    }

    detail::RunBase<Loop> run_;
    X x_, next_;
    Rk4Data<X> w_;
    std::optional<Dopri5<X>> ig_;
    long long k_{0};
    bool finished_{false};
};

/// Sampled control with the loop's own law.
template <typename Loop>
Result run_sampled(Loop& loop) {
    SampledRunner<Loop> run(loop);
    while (!run.done()) {
        loop.control(run.time(), run.state(), run.signals());
        run.advance();
    }
    return run.finish();
}

}  // namespace flexarm

namespace flexarm {

/// A host that owns the clock and the step sizes (an FMU: fmu/src/closed_loop_unit.hpp) steps the
/// runner's loops with HostContinuous and HostSampled: the same grid, steps, law and stop rules as
/// run_continuous and run_sampled, without the recorder and the horizon (the loop's Timing::steps
/// must lie beyond every step taken). The grid is t_k = t0 + k dt. A step to an instant between two
/// grid points splits that grid step: one RK4 step to the instant, then one to the grid point, so
/// the grid (and the controller's samples at every m-th point) stays where it was. With t0 = 0 and
/// steps that land on the grid the states and signals are those of the runner's trace, bit for bit.
template <typename Derived>
class HostSteps {
public:
    double time() const { return grid_time(k_) + s_; }
    double grid_time(long long k) const { return t0_ + static_cast<double>(k) * dt_; }
    long long grid_index() const { return k_; }
    double offset() const { return s_; }  ///< time() - t_k
    /// After advance() returned a stop: the time of the state that broke the rule.
    double stop_time() const { return stop_time_; }

    /// Advances by h > 0 (an end within 1e-9 dt of a grid point lands on it). Returns nullptr, or the
    /// status of the stop rule the next state breaks (its reason in *reason): the state, the time and
    /// the signals then stay those of the last state that passed.
    const char* advance(double h, const char** reason) {
        Derived& d = static_cast<Derived&>(*this);
        const double end = time() + h;
        while (true) {
            const double next = grid_time(k_ + 1);
            if (end >= next - 1e-9 * dt_) {
                stop_time_ = next;
                if (const char* st = d.integrate(time(), s_ == 0.0 ? dt_ : dt_ - s_, s_ == 0.0, reason)) return st;
                ++k_;
                s_ = 0.0;
                d.arrive(true);
                if (std::fabs(end - next) <= 1e-9 * dt_) return nullptr;
            } else {
                const double hs = end - time();
                stop_time_ = end;
                if (const char* st = d.integrate(time(), hs, false, reason)) return st;
                s_ += hs;
                d.arrive(false);
                return nullptr;
            }
        }
    }

protected:
    HostSteps(double t0, double dt) : t0_(t0), dt_(dt) {}
    void set_clock(long long k, double s) {
        k_ = k;
        s_ = s;
    }
    double t0_, dt_;
    long long k_{0};
    double s_{0.0};
    double stop_time_{0.0};
};

/// Continuous control stepped by a host: on the grid (t0 = 0) the loop's own RK4 stages
/// (begin_sample, the reference grid); a split step, or any step when t0 != 0, evaluates the loop at
/// any t (kAnyStage) and writes its signals with write_sample_any(t, x, sig).
template <typename Loop>
class HostContinuous : public HostSteps<HostContinuous<Loop>> {
    using Base = HostSteps<HostContinuous<Loop>>;
    friend Base;

public:
    using X = typename Loop::State;

    HostContinuous(Loop& loop, double t0)
        : Base(t0, loop.timing().dt), loop_(loop), check_(loop, loop.timing().limits), x_(loop.initial()), next_(x_), xdot_(x_),
          sig_(loop.layout().size(), 0.0), on_grid_(t0 == 0.0) {
        detail::size_like(w_, x_);
        if (on_grid_) loop_.begin_sample(0);
        signals_now(true);
    }
    const X& state() const { return x_; }
    const double* signals() const { return sig_.data(); }
    /// Back to a state that advance() reached (an FMU state read back): grid index, offset, state.
    void restore(long long k, double s, const X& x) {
        this->set_clock(k, s);
        x_ = x;
        if (on_grid_) {
            if (k > 0) loop_.begin_sample(k - 1);  // begin_sample(k) takes t_k's reference from the step before
            loop_.begin_sample(k);
        }
        signals_now(s == 0.0);
    }

private:
    const char* integrate(double t, double h, bool whole, const char** reason) {
        if (on_grid_ && whole) {
            auto f = [&](int stage, double ts, const X& xs, X& xd) { loop_.derivative(stage, ts, xs, xd, nullptr); };
            rk4_step(f, t, x_, h, w_, next_);
        } else {
            auto f = [&](int, double ts, const X& xs, X& xd) { loop_.derivative(kAnyStage, ts, xs, xd, nullptr); };
            rk4_step(f, t, x_, h, w_, next_);
        }
        loop_.post_step(next_);
        if (const char* st = check_(loop_, next_, reason)) return st;
        x_.swap(next_);
        return nullptr;
    }
    void arrive(bool at_grid) {
        if (at_grid && on_grid_) loop_.begin_sample(this->k_);
        signals_now(at_grid);
    }
    void signals_now(bool at_grid) {
        const double t = this->time();
        if (on_grid_ && at_grid) {
            loop_.derivative(0, t, x_, xdot_, sig_.data());
            loop_.write_sample(t, x_, sig_.data());
        } else {
            loop_.derivative(kAnyStage, t, x_, xdot_, sig_.data());
            loop_.write_sample_any(t, x_, sig_.data());
        }
    }

    Loop& loop_;
    detail::StopCheck<Loop> check_;
    X x_, next_, xdot_;
    Rk4Data<X> w_;
    std::vector<double> sig_;
    bool on_grid_;
};

/// Sampled control stepped by a host: the law at t0 and at every m-th grid point after (measure,
/// then control), the plant under the held command by RK4 between, as run_sampled.
template <typename Loop>
class HostSampled : public HostSteps<HostSampled<Loop>> {
    using Base = HostSteps<HostSampled<Loop>>;
    friend Base;

public:
    using X = typename Loop::PlantState;

    HostSampled(Loop& loop, double t0)
        : Base(t0, loop.timing().dt), loop_(loop), check_(loop, loop.timing().limits), m_(loop.timing().steps_per_sample),
          x_(loop.plant_initial()), next_(x_), sig_(loop.layout().size(), 0.0) {
        detail::size_like(w_, x_);
        sample();
    }
    const X& state() const { return x_; }
    const double* signals() const { return sig_.data(); }
    /// Back to a state that advance() reached: grid index, offset, plant state and the signals then
    /// (the loop's own state, the law's estimates, delay line and sensors, is the caller's to restore).
    void restore(long long k, double s, const X& x, const double* sig) {
        this->set_clock(k, s);
        x_ = x;
        std::copy(sig, sig + sig_.size(), sig_.begin());
    }

private:
    const char* integrate(double t, double h, bool, const char** reason) {
        auto f = [&](int stage, double ts, const X& xs, X& xd) { loop_.plant_derivative(stage, ts, xs, xd); };
        rk4_step(f, t, x_, h, w_, next_);
        if (const char* st = check_(loop_, next_, reason)) return st;
        x_.swap(next_);
        return nullptr;
    }
    void arrive(bool at_grid) {
        if (at_grid && this->k_ % m_ == 0)
            sample();
        else
            loop_.write_sample(this->time(), x_, sig_.data());
    }
    void sample() {
        const double t = this->time();
        loop_.measure(t, x_, sig_.data());
        loop_.control(t, x_, sig_.data());
        loop_.write_sample(t, x_, sig_.data());
    }

    Loop& loop_;
    detail::StopCheck<Loop> check_;
    long long m_;
    X x_, next_;
    Rk4Data<X> w_;
    std::vector<double> sig_;
};

}  // namespace flexarm
