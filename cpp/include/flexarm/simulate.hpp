// simulate: the canonical grid, stopping rules and trace of spec/SEMANTICS.md.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "controller.hpp"
#include "parameters.hpp"
#include "rk4.hpp"
#include "state.hpp"

namespace flexarm {

enum class Status { ok, diverged, deflection_limit };

inline const char* to_string(Status s) {
    switch (s) {
        case Status::ok: return "ok";
        case Status::diverged: return "diverged";
        case Status::deflection_limit: return "deflection_limit";
    }
    return "unknown";
}

/// One column per signal, one entry per sample t_k = k dt (size = samples).
struct Trace {
    std::vector<double> t, q, q_ref, theta, J_hat, b_hat, error;                 // the seed columns
    std::vector<double> q_dot, theta_dot, filtered_error, elastic_torque, desired_torque, motor_torque;

    std::size_t size() const { return t.size(); }

    /// Column names in CSV order, seed columns first.
    static const std::vector<std::string>& columns() {
        static const std::vector<std::string> names{"t", "q", "q_ref", "theta", "J_hat", "b_hat", "error", "q_dot", "theta_dot",
                                                    "filtered_error", "elastic_torque", "desired_torque", "motor_torque"};
        return names;
    }
    /// Columns in the order of columns().
    std::vector<const std::vector<double>*> column_data() const { return columns_of(*this); }
    std::vector<std::vector<double>*> column_data() { return columns_of(*this); }

private:
    template <typename Self>
    static auto columns_of(Self& s) -> std::vector<decltype(&s.t)> {
        return {&s.t,     &s.q,         &s.q_ref,          &s.theta,          &s.J_hat,         &s.b_hat,       &s.error,
                &s.q_dot, &s.theta_dot, &s.filtered_error, &s.elastic_torque, &s.desired_torque, &s.motor_torque};
    }
};

struct Summary {
    Status status{Status::ok};
    std::string reason{};
    double stop_time{0.0};  ///< t of the failing sample, or t_N
    long long steps{0};     ///< samples - 1
    double rms_error{0.0}, max_abs_error{0.0};
    double J_hat_final{0.0}, b_hat_final{0.0};
    double q_final{0.0}, q_dot_final{0.0}, theta_final{0.0}, theta_dot_final{0.0};
};

struct Result {
    Trace trace;
    Summary summary;
};

namespace detail {
inline void record(Trace& tr, std::size_t k, double t, const State<double>& x, const ControlOutput<double>& c) {
    tr.t[k] = t;
    tr.q[k] = x[kQ];
    tr.q_ref[k] = c.q_ref;
    tr.theta[k] = x[kTheta];
    tr.J_hat[k] = x[kJHat];
    tr.b_hat[k] = x[kBHat];
    tr.error[k] = c.error;
    tr.q_dot[k] = x[kQDot];
    tr.theta_dot[k] = x[kThetaDot];
    tr.filtered_error[k] = c.filtered_error;
    tr.elastic_torque[k] = c.elastic_torque;
    tr.desired_torque[k] = c.desired_torque;
    tr.motor_torque[k] = c.motor_torque;
}
}  // namespace detail

/// Runs a validated scenario. All memory is allocated before the first step.
inline Result simulate(const Scenario& sc) {
    const long long n = sc.steps();
    const double dt = sc.sim.dt;
    Result res;
    for (auto* col : res.trace.column_data()) col->assign(static_cast<std::size_t>(n + 1), 0.0);

    State<double> x{sc.initial.state[0], sc.initial.state[1], sc.initial.state[2], sc.initial.state[3], sc.initial.J_hat, sc.initial.b_hat};
    Summary& sm = res.summary;
    sm.stop_time = static_cast<double>(n) * dt;
    long long last = n;
    ControlOutput<double> c;
    ReferenceSample<double> r0 = reference<double>(sc.reference, 0.0), r1;
    double t_end = 0.0;  // t_{k-1} + dt, where the previous step evaluated r1
    for (long long k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) * dt;
        r0 = (k > 0 && t_end == t) ? r1 : reference<double>(sc.reference, t);  // reuse only when bit-identical
        const State<double> next = rk4_step<double>(sc, t, x, dt, r0, r1, &c);
        t_end = t + dt;
        detail::record(res.trace, static_cast<std::size_t>(k), t, x, c);
        bool finite = true;
        for (double v : next) finite = finite && std::isfinite(v);
        const double t_next = static_cast<double>(k + 1) * dt;
        if (!finite) {
            sm.status = Status::diverged;
            sm.reason = "non-finite state";
        } else if (sc.sim.max_deflection > 0.0 && std::fabs(next[kTheta] - next[kQ]) > sc.sim.max_deflection) {
            sm.status = Status::deflection_limit;
            sm.reason = "|theta - q| exceeds limits.max_deflection";
        }
        if (sm.status != Status::ok) {
            sm.stop_time = t_next;
            last = k;
            break;
        }
        x = next;
    }
    if (sm.status == Status::ok) {
        // The last sample's controller signals need one more evaluation at (t_N, x_N).
        const double t = static_cast<double>(n) * dt;
        closed_loop_derivative<double>(sc, reference<double>(sc.reference, t), x, &c);
        detail::record(res.trace, static_cast<std::size_t>(n), t, x, c);
    }
    const auto samples = static_cast<std::size_t>(last + 1);
    for (auto* col : res.trace.column_data()) col->resize(samples);

    double sum_sq = 0.0, max_abs = 0.0;
    for (double e : res.trace.error) {
        sum_sq += e * e;
        max_abs = std::max(max_abs, std::fabs(e));
    }
    sm.steps = last;
    sm.rms_error = std::sqrt(sum_sq / static_cast<double>(samples));
    sm.max_abs_error = max_abs;
    sm.q_final = x[kQ];
    sm.q_dot_final = x[kQDot];
    sm.theta_final = x[kTheta];
    sm.theta_dot_final = x[kThetaDot];
    sm.J_hat_final = x[kJHat];
    sm.b_hat_final = x[kBHat];
    return res;
}

}  // namespace flexarm
