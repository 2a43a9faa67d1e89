// simulate_batch: many scenarios in one call, on several threads, each thread with its own
// workspace. By default a run keeps its summary only: a continuous run accumulates the figures
// sample by sample and records no trace (its reference comes from ReferenceGrid, within a few ulp of
// simulate()'s); a sampled run records its trace in the thread's workspace and keeps the summary.
// With keep_traces, and for every plant kind but flexible_joint_1, each run is simulate() itself.
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../core/error.hpp"
#include "../core/parameters.hpp"
#include "../core/validate.hpp"
#include "../reference.hpp"
#include "closed_loop.hpp"
#include "rk4.hpp"
#include "simulate.hpp"
#include "stability.hpp"
#include "stop_rules.hpp"

#if defined(__GNUC__)
#define FLEXARM_FLATTEN __attribute__((flatten))  // inline every call: lets two runs' steps interleave
#else
#define FLEXARM_FLATTEN
#endif

namespace flexarm {

struct BatchOptions {
    unsigned threads{0};       ///< 0 = one per hardware thread; never more than scenarios
    bool keep_traces{false};   ///< keep each run's trace (memory: about 13 x 8 bytes per sample and run)
};

/// Status of a scenario that failed validation; its reason is "key: rule".
inline constexpr const char* kInvalidStatus = "invalid";

namespace detail {

/// Running figures of the common summary (detail::finish_common), one sample at a time.
struct SummaryAccumulator {
    double sum_sq{0.0}, max_abs{0.0}, peak_deflection{0.0}, peak_torque{0.0};
    long long saturated{0}, samples{0};

    /// (e_k, plant outputs at t_k, whether the command saturates at t_k) => the figures so far.
    void add(double error, const PlantOutputs& y, bool sat) {
        sum_sq += error * error;
        max_abs = std::max(max_abs, std::fabs(error));
        peak_deflection = std::max(peak_deflection, std::fabs(y.theta - y.q));
        peak_torque = std::max(peak_torque, std::fabs(y.elastic_torque));
        saturated += sat ? 1 : 0;
        ++samples;
    }
};

/// Continuous control (the golden semantics) without a trace, one step at a time: the summary of
/// simulate_continuous(). Two runs stepped in turn on one thread overlap their dependency chains
/// (the divisions of each stage), which is faster than running them one after the other.
class ContinuousSummaryRun {
public:
    using X = LoopModel::State;

    explicit ContinuousSummaryRun(const LoopModel& L)
        : L_(L), S_(L), grid_(L.reference, L.dt), rules_(active_stop_rules(L.limits)), x_(L.initial) {
        sm_.stop_time = static_cast<double>(L.steps) * L.dt;
        last_ = L.steps;
        r0_ = grid_.at(0);
    }

    /// Integrates step k -> k + 1 and adds sample k; false once the run has ended (t_N or a stop).
    FLEXARM_FLATTEN bool step() {
        if (k_ == L_.steps) return false;
        const double t = static_cast<double>(k_) * L_.dt;
        rh_ = grid_.at(2 * k_ + 1);
        r1_ = grid_.at(2 * k_ + 2);
        auto f = [this](int stage, double ts, const X& xs, X& xdot) {
            loop_derivative(L_, S_, ts, stage == 0 ? r0_ : (stage == 3 ? r1_ : rh_), xs, xdot, nullptr, stage == 0 ? &sat_ : nullptr);
        };
        rk4_step(f, t, x_, L_.dt, w_, next_);
        auto a_hat = next_.template tail<2>();
        clamp_into(L_.controller.box, a_hat);
        acc_.add(x_[0] - r0_.q, plant_outputs(L_.plant, x_.template head<4>()), sat_);
        const char* reason = nullptr;
        if (const char* status = check_stop(rules_, L_.limits, L_, next_, next_.template head<4>(), &reason)) {
            sm_.status = status;
            sm_.reason = reason;
            sm_.stop_time = static_cast<double>(k_ + 1) * L_.dt;
            last_ = k_;
            k_ = L_.steps;
            return false;
        }
        x_ = next_;
        r0_ = r1_;
        ++k_;
        return true;
    }

    /// The summary; call once, after step() returned false.
    Summary finish() {
        if (sm_.ok()) {  // the last sample's saturation needs one more evaluation at (t_N, x_N)
            X xd;
            loop_derivative(L_, S_, static_cast<double>(L_.steps) * L_.dt, r0_, x_, xd, nullptr, &sat_);
            acc_.add(x_[0] - r0_.q, plant_outputs(L_.plant, x_.template head<4>()), sat_);
        }
        const double samples = static_cast<double>(acc_.samples);
        sm_.steps = last_;
        sm_.rms_error = std::sqrt(acc_.sum_sq / samples);
        sm_.max_abs_error = acc_.max_abs;
        sm_.peak_deflection = acc_.peak_deflection;
        sm_.peak_elastic_torque = acc_.peak_torque;
        sm_.saturation_fraction = L_.actuator.limited() ? static_cast<double>(acc_.saturated) / samples : 0.0;
        sm_.q_final = x_[0];
        sm_.q_dot_final = x_[1];
        sm_.theta_final = x_[2];
        sm_.theta_dot_final = x_[3];
        sm_.J_hat_final = x_[4];
        sm_.b_hat_final = x_[5];
        return sm_;
    }

private:
    const LoopModel& L_;
    LoopSignals S_;
    ReferenceGrid grid_;
    std::vector<const StopRule*> rules_;
    Rk4Data<X> w_;
    X x_, next_;
    ReferenceSample r0_, rh_, r1_;
    bool sat_{false};
    long long k_{0}, last_{0};
    SummaryAccumulator acc_;
    Summary sm_;
};

inline Summary simulate_continuous_summary(const LoopModel& L) {
    ContinuousSummaryRun run(L);
    while (run.step()) {
    }
    return run.finish();
}

/// The warnings simulate() gives a one-joint run (keep in step with it).
inline std::vector<std::pair<std::string, std::string>> run_warnings(const Scenario& sc, const LoopModel& L) {
    auto out = warnings(sc);
    for (auto& w : step_stability_warnings(L)) out.push_back(std::move(w));
    return out;
}

/// Whether a scenario takes the trace-free continuous path (else simulate() or the sampled loop).
inline bool continuous_summary_path(const Scenario& sc, const BatchOptions& opt) {
    return !opt.keep_traces && sc.plant.kind == "flexible_joint_1" && sc.controller.kind == "two_loop_adaptive" && !(sc.controller.sample_period > 0.0) &&
           sc.adaptation.stiffness != "estimate" && sc.controller.inner_loop != "backstepping" && sc.sim.integrator == "rk4";
}

inline Result invalid_result(const ValidationError& e) {
    Result res;
    res.summary.status = kInvalidStatus;
    res.summary.reason = e.what();
    res.summary.rms_error = res.summary.max_abs_error = std::nan("");
    return res;
}

/// (scenario, options) => its result; a scenario that breaks a rule gives status "invalid".
inline Result run_one(const Scenario& sc, const BatchOptions& opt) {
    Result res;
    try {
        sc.validate();
        // Other plant kinds, other controller kinds and the stiffness estimate: simulate() itself.
        if (opt.keep_traces || sc.plant.kind != "flexible_joint_1" || sc.controller.kind != "two_loop_adaptive" || sc.adaptation.stiffness == "estimate" ||
            sc.controller.inner_loop == "backstepping" || sc.sim.integrator != "rk4") {
            res = simulate(sc);
            if (!opt.keep_traces) res.trace = Trace{};
            return res;
        }
        const LoopModel L(sc);
        if (L.sampled()) {
            res.summary = simulate_sampled(L).summary;
            res.warnings = run_warnings(sc, L);
        } else {
            res.summary = simulate_continuous_summary(L);
            res.warnings = run_warnings(sc, L);
        }
    } catch (const ValidationError& e) {
        res = invalid_result(e);
    }
    return res;
}

/// (two runs) => each one step further; whether each goes on. One body for both, so the CPU overlaps them.
FLEXARM_FLATTEN inline void step_both(ContinuousSummaryRun& a, bool& more_a, ContinuousSummaryRun& b, bool& more_b) {
    more_a = a.step();
    more_b = b.step();
}

/// One of a thread's two interleaved continuous runs.
struct Lane {
    std::size_t index{0};
    std::unique_ptr<LoopModel> model;
    std::unique_ptr<ContinuousSummaryRun> run;
    bool busy() const { return run != nullptr; }
};

/// A thread's work: scenarios from the shared counter; continuous one-joint runs two at a time,
/// stepped in turn, the others through run_one().
inline void batch_worker(const std::vector<Scenario>& scs, const BatchOptions& opt, std::vector<Result>& out,
                         std::atomic<std::size_t>& next, const std::atomic<bool>& failed) {
    auto take = [&](Lane& lane) {
        for (std::size_t i; !failed.load() && (i = next.fetch_add(1)) < scs.size();) {
            const Scenario& sc = scs[i];
            if (!continuous_summary_path(sc, opt)) {
                out[i] = run_one(sc, opt);
                continue;
            }
            try {
                sc.validate();
                lane.index = i;
                lane.model = std::make_unique<LoopModel>(sc);
                lane.run = std::make_unique<ContinuousSummaryRun>(*lane.model);
                out[i].warnings = run_warnings(sc, *lane.model);
                return;
            } catch (const ValidationError& e) {
                out[i] = invalid_result(e);
            }
        }
    };
    auto done = [&](Lane& lane) {
        out[lane.index].summary = lane.run->finish();
        lane.run.reset();
        lane.model.reset();
        take(lane);
    };
    Lane a, b;
    take(a);
    take(b);
    while (a.busy() && b.busy()) {
        bool more_a, more_b;
        step_both(*a.run, more_a, *b.run, more_b);
        if (!more_a) done(a);
        if (!more_b) done(b);
    }
    for (Lane* lane : {&a, &b})
        while (lane->busy()) {
            while (lane->run->step()) {
            }
            done(*lane);
        }
}

}  // namespace detail

/// (scenarios, options) => one result per scenario, in the same order. Threads take the next
/// scenario from a shared counter, so uneven run lengths balance out; each steps two continuous
/// runs in turn, each run in its own workspace. A scenario that breaks a
/// rule does not stop the others: its status is "invalid" and its reason names the key and rule.
/// Any other exception (out of memory) is rethrown after every thread has stopped.
inline std::vector<Result> simulate_batch(const std::vector<Scenario>& scenarios, const BatchOptions& opt = {}) {
    std::vector<Result> out(scenarios.size());
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    auto work = [&](std::exception_ptr* err) {
        try {
            detail::batch_worker(scenarios, opt, out, next, failed);
        } catch (...) {
            *err = std::current_exception();
            failed = true;
        }
    };
    unsigned n = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
    n = static_cast<unsigned>(std::min<std::size_t>(n, scenarios.size()));
    if (n <= 1) {
        work(&error);
    } else {
        std::vector<std::exception_ptr> errors(n);
        std::vector<std::thread> pool;
        pool.reserve(n - 1);
        for (unsigned i = 1; i < n; ++i) pool.emplace_back(work, &errors[i]);
        work(&errors[0]);
        for (auto& th : pool) th.join();
        for (auto& e : errors)
            if (e && !error) error = e;
    }
    if (error) std::rethrow_exception(error);
    return out;
}

}  // namespace flexarm
