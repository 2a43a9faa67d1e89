// The closed loop of the flexible link (plant.kind = "flexible_link"): the link of
// plant/flexible_link.hpp driven at the hub by the lesson's adaptive outer loop, with the core-v2
// options (saturation, sensing, sampling and delay, disturbances, stop rules).
//   e = q - q_d, q_dot_r = q_d' - lambda e, q_ddot_r = q_d'' - lambda e', s = q' - q_dot_r
//   u = J_hat q_ddot_r + b_hat q_dot_r - k_s s,   a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0))
// The drive is rigid, so the motor loop of the two-loop law has no spring to act through: the hub
// torque is the outer loop's desired torque, and (J_hat, b_hat) estimate the link's rigid-body inertia
// and the hub friction. The sensors see the hub: q, q' (link_counts, link_noise; motor = hub).
// Continuous control integrates [x, J_hat, b_hat]; sampled control holds u over each period.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "../actuator/saturation.hpp"
#include "../control/two_loop_adaptive.hpp"
#include "../core/error.hpp"
#include "../core/validate.hpp"
#include "../plant/disturbance.hpp"
#include "../plant/flexible_link.hpp"
#include "../reference.hpp"
#include "../sensing/sensor.hpp"
#include "simulate.hpp"

namespace flexarm {

/// Highest natural frequency of the simulated link on its hub: sqrt of the largest eigenvalue of
/// (K, M) [rad/s].
inline double highest_link_frequency(const FlexibleLink& m) {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.modal.stiffness_matrix(), m.modal.mass_matrix(),
                                                                        Eigen::EigenvaluesOnly);
    return std::sqrt(es.eigenvalues()[m.r]);
}

/// Lowest non-zero natural frequency of the simulated link on its hub [rad/s].
inline double first_link_frequency(const FlexibleLink& m) {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(m.modal.stiffness_matrix(), m.modal.mass_matrix(),
                                                                        Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(es.eigenvalues()[1], 0.0));
}

/// The flexible link's own rules, checked when the run starts (after Scenario::validate()).
inline void validate_flexible_link(const Scenario& sc, const FlexibleLink* model = nullptr) {
    if (sc.plant.modes < 1 || sc.plant.modes > 30)
        throw ValidationError("plant.modes", "must be 1 to 30 for plant.kind = flexible_link (got " + std::to_string(sc.plant.modes) + ")");
    if (sc.initial.state[2] != sc.initial.state[0] || sc.initial.state[3] != sc.initial.state[1])
        throw ValidationError("initial.state", "flexible_link: the drive is rigid, so theta = q and theta_dot = q_dot at t = 0");
    if (sc.link.design_modes > sc.plant.modes)
        throw ValidationError("link.design_modes", "must be at most plant.modes = " + std::to_string(sc.plant.modes) + " (0 = plant.modes; got " +
                                                       std::to_string(sc.link.design_modes) + ")");
    if (sc.link.shaper_damping >= 1.0)
        throw ValidationError("link.shaper_damping", "must be < 1: the shaper cancels an oscillatory mode (got " + detail::show(sc.link.shaper_damping) + ")");
    const FlexibleLink own = model ? *model : FlexibleLink(sc.plant);
    const double w = highest_link_frequency(own);
    const double h = 2.0 * 3.14159265358979323846 / (20.0 * w);
    if (sc.sim.dt > h)
        throw ValidationError("sim.dt", "must resolve the highest simulated mode of the link: dt <= 2*pi/(20*omega_max) = " + detail::show(h) +
                                            " s for omega_max = " + detail::show(w) + " rad/s (got " + detail::show(sc.sim.dt) + ")");
}

/// An input shaper on the reference (Singer and Seering's zero-vibration shapers): the command is
/// sum_i A_i q_d(t - t_i), with q_d = the hub's initial angle (at rest) before t = 0, so that a reference
/// that starts away from the hub is a step the shaper shapes too. For a mode of frequency omega and damping
/// zeta, K = exp(-zeta pi / sqrt(1 - zeta^2)), T = pi / (omega sqrt(1 - zeta^2)):
///   zv:  A = (1, K) / (1 + K), t = (0, T);   zvd: A = (1, 2K, K^2) / (1 + K)^2, t = (0, T, 2T).
/// Either leaves no residual vibration of that mode after the last impulse; zvd also has zero slope in omega.
struct InputShaper {
    int n{1};
    double A[3]{1.0, 0.0, 0.0}, t[3]{0.0, 0.0, 0.0};
    InputShaper() = default;
    InputShaper(const std::string& kind, double omega, double zeta) {
        if (kind == "none") return;
        const double s = std::sqrt(1.0 - zeta * zeta), K = std::exp(-zeta * 3.14159265358979323846 / s);
        const double T = 3.14159265358979323846 / (omega * s);
        if (kind == "zv") {
            n = 2;
            A[0] = 1.0 / (1.0 + K), A[1] = K / (1.0 + K);
            t[1] = T;
        } else {  // zvd
            n = 3;
            const double d = (1.0 + K) * (1.0 + K);
            A[0] = 1.0 / d, A[1] = 2.0 * K / d, A[2] = K * K / d;
            t[1] = T, t[2] = 2.0 * T;
        }
    }
    bool active() const { return n > 1; }
    /// The shaped reference at t; `rest` is q_d before t = 0 (the hub's initial angle).
    ReferenceSample operator()(const ReferenceParameters& p, double time, double rest) const {
        if (!active()) return reference(p, time);
        ReferenceSample out;
        for (int i = 0; i < n; ++i) {
            const double tau = time - t[i];
            ReferenceSample r = tau < 0.0 ? ReferenceSample{rest, 0.0, 0.0} : reference(p, tau);
            out.q += A[i] * r.q, out.q_dot += A[i] * r.q_dot, out.q_ddot += A[i] * r.q_ddot;
        }
        return out;
    }
};

/// Model of the flexible link's loop.
struct LinkLoop {
    FlexibleLink plant;
    TwoLoopAdaptive controller;
    Actuator actuator;
    Sensor sensor;
    DisturbanceParameters disturbance;
    bool disturbed;
    ReferenceParameters reference;
    LinkControlParameters weights;
    int design_modes;      ///< modes of the design model; the plant's modes above are the omitted ones
    double design_frequency;  ///< the design model's first frequency on its hub [rad/s]
    InputShaper shaper;
    Limits limits;
    double dt;
    long long steps, record_every, steps_per_sample, delay;
    double sample_period;
    Eigen::VectorXd initial;  ///< [x (2 (r + 1)), J_hat, b_hat]

    explicit LinkLoop(const Scenario& sc)
        : plant(sc.plant), controller(sc.controller, sc.adaptation, sc.plant), actuator(sc.actuator), sensor(sc.sensing),
          disturbance(sc.disturbance), disturbed(!is_zero(sc.disturbance.link) || !is_zero(sc.disturbance.motor)),
          reference(sc.reference), weights(sc.link),
          design_modes(sc.link.design_modes > 0 ? static_cast<int>(sc.link.design_modes) : static_cast<int>(sc.plant.modes)),
          design_frequency(first_link_frequency(design_model(sc))),
          shaper(sc.link.shaper, sc.link.shaper_frequency > 0.0 ? sc.link.shaper_frequency : design_frequency, sc.link.shaper_damping),
          limits(sc.limits), dt(sc.sim.dt), steps(sc.steps()), record_every(sc.sim.record_every),
          steps_per_sample(sc.steps_per_sample()), delay(sc.controller.delay_samples),
          sample_period(static_cast<double>(sc.steps_per_sample()) * sc.sim.dt) {
        const int nx = plant.nx();
        initial = Eigen::VectorXd::Zero(nx + 2);
        initial[0] = sc.initial.state[0];
        initial[plant.r + 1] = sc.initial.state[1];
        initial[nx] = sc.initial.J_hat;
        initial[nx + 1] = sc.initial.b_hat;
    }
    bool sampled() const { return steps_per_sample > 0; }
    bool omits() const { return design_modes < plant.r; }
    /// The link as the design sees it: the plant on link.design_modes modes.
    static FlexibleLink design_model(const Scenario& sc) {
        PlantParameters p = sc.plant;
        if (sc.link.design_modes > 0 && sc.link.design_modes < p.modes) p.modes = sc.link.design_modes;
        return FlexibleLink(p);
    }
    /// What the controller tracks at t: the reference, shaped when link.shaper is on.
    ReferenceSample command(double t) const { return shaper(reference, t, initial[0]); }
    /// Disturbance torque on the hub at t: d_link + d_motor (both act on the one hub equation) [N·m].
    double hub_disturbance(double t) const {
        return disturbed ? flexarm::disturbance(disturbance.link, t) + flexarm::disturbance(disturbance.motor, t) : 0.0;
    }
};

/// Slots of the link loop's signal buffer: the profile's (theta = q, elastic_torque = the root
/// moment EI w''(0)), the options', then the link's own.
struct LinkLoopSignals {
    SignalLayout layout;
    std::size_t t, q_ref, error;
    PlantSignals plant;
    ControllerSignals controller;
    std::size_t applied_torque{kNoSlot}, saturated{kNoSlot}, q_measured{kNoSlot}, q_dot_measured{kNoSlot}, d_hub{kNoSlot};
    std::size_t q_command{kNoSlot}, omitted_energy{kNoSlot};
    LinkSignals link;

    explicit LinkLoopSignals(const LinkLoop& L)
        : t(layout.add("t", "s")), q_ref(layout.add("q_ref", "rad")), error(layout.add("error", "rad")), plant(layout),
          controller(layout), link(add_options(L), L.plant) {}

    void put(std::size_t slot, double v, double* sig) const {
        if (slot != kNoSlot) sig[slot] = v;
    }
    template <typename X>
    void write_plant(const LinkLoop& L, const X& x, double* sig) const {
        const LinkOutputs y = link_outputs(L.plant, x);
        plant.write({y.q, y.q_dot, y.q, y.q_dot, y.root_moment}, sig);
        link.write(L.plant, x, y, sig);
        put(omitted_energy, modal_energy(L.plant, x, L.design_modes), sig);
    }

private:
    SignalLayout& add_options(const LinkLoop& L) {
        if (L.actuator.limited() || L.delay > 0) applied_torque = layout.add("applied_torque", "N·m");
        if (L.actuator.limited()) saturated = layout.add("saturated", "1");
        if (!L.sensor.exact) {
            q_measured = layout.add("q_measured", "rad");
            q_dot_measured = layout.add("q_dot_measured", "rad/s");
        }
        if (L.disturbed) d_hub = layout.add("d_hub", "N·m");
        if (L.shaper.active()) q_command = layout.add("q_command", "rad");
        if (L.omits()) omitted_energy = layout.add("omitted_energy", "J");
        return layout;
    }
};

namespace detail {

/// (loop, q_d(t), measurement, a_hat) => controller signals with u = the outer loop's torque.
inline void link_control(const LinkLoop& L, const ReferenceSample& r, const Measurement& m, const TwoLoopAdaptive::State& a_hat,
                         ControlOutput& c) {
    control(L.controller, r, m, a_hat, c);
    c.motor_torque = c.desired_torque;
}

template <typename X>
const char* check_link_stop(const std::vector<const StopRule*>& rules, const LinkLoop& L, const X& next, const char** reason) {
    for (int i = 0; i < next.size(); ++i)
        if (!std::isfinite(next[i])) {
            *reason = "non-finite state";
            return "diverged";
        }
    if (!rules.empty()) {
        const LinkOutputs y = link_outputs(L.plant, next);
        const PlantOutputs p{y.q, y.q_dot, y.q, y.q_dot, y.root_moment};
        for (const StopRule* rule : rules)
            if (rule->violated(L.limits, p)) {
                *reason = rule->reason;
                return rule->status;
            }
    }
    return nullptr;
}

/// The recorder's figures a link summary needs: the one-joint ones, |w(L)| and the squares J_c integrates.
struct LinkSummaryTracks {
    SummaryTracks joint;
    std::size_t tip_deflection, error, effort, omitted;
    std::vector<std::size_t> eta, eta_dot;
    std::string effort_column;
};

inline LinkSummaryTracks track_link_summary(Recorder& rec, const SignalLayout& layout, const FlexibleLink& m) {
    LinkSummaryTracks k{track_summary(rec, layout), rec.track(layout, "tip_deflection"), rec.track(layout, "error"), 0,
                        rec.track(layout, "omitted_energy"), {}, {}, {}};
    // u in J_c is the torque the hub receives: the saturated, delayed command when those options are on.
    k.effort_column = layout.find("applied_torque") < layout.size() ? "applied_torque" : "motor_torque";
    k.effort = rec.track(layout, k.effort_column);
    for (int i = 0; i < m.r; ++i) {
        k.eta.push_back(rec.track(layout, "eta_" + std::to_string(i + 1)));
        k.eta_dot.push_back(rec.track(layout, "eta_dot_" + std::to_string(i + 1)));
    }
    return k;
}

/// int_0^T v^2 dt by the trapezoid rule over every sample: dt (sum v_k^2 - (v_0^2 + v_last^2) / 2).
inline double integral_of_square(const ColumnFigures& f, const Trace& tr, const std::string& column, double dt) {
    const std::vector<double>* c = tr.column(column);
    if (c == nullptr || c->empty()) return 0.0;
    return dt * (f.sum_sq - 0.5 * (c->front() * c->front() + c->back() * c->back()));
}

/// The profile's figures, with peak_deflection the largest |w(L)| / L [rad], and the link's own:
/// its first frequency on the hub and the composite index J_c of link.cost_*.
inline void finish_link_summary(Summary& sm, const Recorder& rec, const LinkSummaryTracks& k, const Trace& tr, long long last,
                                const FlexibleLink& m, const LinkControlParameters& w, double dt) {
    finish_summary(sm, rec, k.joint, tr, last);
    Summary::Link f;
    f.peak_tip_deflection = rec.figures(k.tip_deflection).max_abs;
    sm.peak_deflection = f.peak_tip_deflection / m.geometry.length;
    f.first_frequency = first_link_frequency(m);
    f.cost_error = w.cost_error * integral_of_square(rec.figures(k.error), tr, "error", dt);
    f.cost_effort = w.cost_effort * integral_of_square(rec.figures(k.effort), tr, k.effort_column, dt);
    for (int i = 0; i < m.r; ++i) {
        const std::string n = std::to_string(i + 1);
        const std::size_t j = static_cast<std::size_t>(i);
        f.cost_modal += w.cost_modal * m.k[i] * integral_of_square(rec.figures(k.eta[j]), tr, "eta_" + n, dt);
        f.cost_modal_rate += w.cost_modal_rate * integral_of_square(rec.figures(k.eta_dot[j]), tr, "eta_dot_" + n, dt);
    }
    f.composite_index = f.cost_error + f.cost_modal + f.cost_modal_rate + f.cost_effort;
    f.omitted_energy_peak = rec.figures(k.omitted).max_abs;
    f.omitted_energy_mean = rec.samples() ? rec.figures(k.omitted).sum / static_cast<double>(rec.samples()) : 0.0;
    sm.link = f;
}

}  // namespace detail

/// Continuous control: controller in every RK4 stage, estimates integrated with the plant.
inline Result simulate_link_continuous(const LinkLoop& L) {
    using X = Eigen::VectorXd;
    const int nx = L.plant.nx(), n = L.plant.r + 1;
    const long long N = L.steps;
    const LinkLoopSignals S(L);
    Recorder rec(S.layout, static_cast<std::size_t>(N + 1), L.record_every);
    const detail::LinkSummaryTracks tracks = detail::track_link_summary(rec, S.layout, L.plant);
    std::vector<double> sig(S.layout.size(), 0.0);
    const auto rules = active_stop_rules(L.limits);
    Rk4Data<X> w;
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(nx + 2);
    X x = L.initial, next = L.initial;
    Result res;
    Summary& sm = res.summary;
    sm.stop_time = static_cast<double>(N) * L.dt;
    long long last = N;
    auto eval = [&](double t, const X& xs, X& xd, double* out) {
        const ReferenceSample r = L.command(t), rd = L.shaper.active() ? reference(L.reference, t) : r;
        const Measurement m = measure_continuous(L.sensor, (FlexibleJoint1::State() << xs[0], xs[n], xs[0], xs[n]).finished());
        const TwoLoopAdaptive::State a_hat = xs.template tail<2>();
        ControlOutput c;
        detail::link_control(L, r, m, a_hat, c);
        const double u = apply_actuator(L.actuator, c.motor_torque);
        const bool sat = saturates(L.actuator, c.motor_torque);
        if (sat && L.controller.freeze_on_saturation) c.rate.setZero();
        const double d = L.hub_disturbance(t);
        link_derivative(L.plant, xs, u + d, xd);
        xd.template tail<2>() = c.rate;
        if (out) {
            out[S.t] = t;
            out[S.q_ref] = rd.q;
            out[S.error] = xs[0] - rd.q;
            S.put(S.q_command, r.q, out);
            S.write_plant(L, xs, out);
            S.controller.write(a_hat, c, out);
            S.put(S.applied_torque, u, out);
            S.put(S.saturated, sat ? 1.0 : 0.0, out);
            S.put(S.q_measured, m.q, out);
            S.put(S.q_dot_measured, m.q_dot, out);
            S.put(S.d_hub, d, out);
        }
    };
    for (long long k = 0; k < N; ++k) {
        const double t = static_cast<double>(k) * L.dt;
        rk4_step([&](int stage, double ts, const X& xs, X& xd) { eval(ts, xs, xd, stage == 0 ? sig.data() : nullptr); }, t, x, L.dt, w, next);
        auto a_hat = next.tail<2>();
        clamp_into(L.controller.box, a_hat);
        rec.record(static_cast<std::size_t>(k), sig.data());
        const char* reason = nullptr;
        if (const char* status = detail::check_link_stop(rules, L, next, &reason)) {
            sm.status = status;
            sm.reason = reason;
            sm.stop_time = static_cast<double>(k + 1) * L.dt;
            last = k;
            break;
        }
        x.swap(next);
    }
    if (sm.ok()) {
        eval(static_cast<double>(N) * L.dt, x, w.k1, sig.data());
        rec.record(static_cast<std::size_t>(N), sig.data());
    }
    res.trace = rec.finish(static_cast<std::size_t>(last + 1));
    detail::finish_link_summary(sm, rec, tracks, res.trace, last, L.plant, L.weights, L.dt);
    return res;
}

/// Sampled control: the controller runs every sample_period on the measured hub, its command is held
/// (zero-order hold), delayed by whole samples and saturated; the plant integrates at dt between.
inline Result simulate_link_sampled(const LinkLoop& L) {
    using X = Eigen::VectorXd;
    const int nx = L.plant.nx(), n = L.plant.r + 1;
    const long long N = L.steps, m = L.steps_per_sample;
    const LinkLoopSignals S(L);
    Recorder rec(S.layout, static_cast<std::size_t>(N + 1), L.record_every);
    const detail::LinkSummaryTracks tracks = detail::track_link_summary(rec, S.layout, L.plant);
    std::vector<double> sig(S.layout.size(), 0.0);
    const auto rules = active_stop_rules(L.limits);
    SensorData sensor_data(L.sensor);
    std::vector<double> queue(static_cast<std::size_t>(L.delay + 1), 0.0);
    std::size_t head = 0;
    Rk4Data<X> w;
    for (X* v : {&w.k1, &w.k2, &w.k3, &w.k4, &w.stage}) v->setZero(nx);
    X x = L.initial.head(nx), next = x;
    TwoLoopAdaptive::State a_hat = L.initial.tail<2>();
    Result res;
    Summary& sm = res.summary;
    sm.stop_time = static_cast<double>(N) * L.dt;
    long long last = N;
    double applied = 0.0;
    for (long long k = 0; k <= N; ++k) {
        const double t = static_cast<double>(k) * L.dt;
        const ReferenceSample r = L.command(t), rd = L.shaper.active() ? reference(L.reference, t) : r;
        if (k % m == 0) {  // a controller sample
            const Measurement meas =
                measure_sampled(L.sensor, sensor_data, (FlexibleJoint1::State() << x[0], x[n], x[0], x[n]).finished(), L.sample_period);
            ControlOutput c;
            detail::link_control(L, r, meas, a_hat, c);
            S.controller.write(a_hat, c, sig.data());
            const bool frozen = L.controller.freeze_on_saturation && saturates(L.actuator, c.motor_torque);
            if (!frozen) sampled_update(L.controller, a_hat, c.rate, L.sample_period);
            queue[head] = c.motor_torque;
            head = (head + 1) % queue.size();
            const double u_delayed = queue[head];
            applied = apply_actuator(L.actuator, u_delayed);
            S.put(S.applied_torque, applied, sig.data());
            S.put(S.saturated, saturates(L.actuator, u_delayed) ? 1.0 : 0.0, sig.data());
            S.put(S.q_measured, meas.q, sig.data());
            S.put(S.q_dot_measured, meas.q_dot, sig.data());
        }
        sig[S.t] = t;
        sig[S.q_ref] = rd.q;
        sig[S.error] = x[0] - rd.q;
        S.put(S.q_command, r.q, sig.data());
        S.write_plant(L, x, sig.data());
        S.put(S.d_hub, L.hub_disturbance(t), sig.data());
        rec.record(static_cast<std::size_t>(k), sig.data());
        if (k == N) break;
        rk4_step([&](int, double ts, const X& xs, X& xd) { link_derivative(L.plant, xs, applied + L.hub_disturbance(ts), xd); }, t, x, L.dt, w,
                 next);
        const char* reason = nullptr;
        if (const char* status = detail::check_link_stop(rules, L, next, &reason)) {
            sm.status = status;
            sm.reason = reason;
            sm.stop_time = static_cast<double>(k + 1) * L.dt;
            last = k;
            break;
        }
        x.swap(next);
    }
    res.trace = rec.finish(static_cast<std::size_t>(last + 1));
    detail::finish_link_summary(sm, rec, tracks, res.trace, last, L.plant, L.weights, L.dt);
    return res;
}

/// Runs a validated flexible-link scenario (continuous or sampled, as the scenario says).
inline Result simulate_flexible_link(const Scenario& sc) {
    const LinkLoop L(sc);
    validate_flexible_link(sc, &L.plant);
    Result res = L.sampled() ? simulate_link_sampled(L) : simulate_link_continuous(L);
    const double T = sc.controller.sample_period, w1 = std::sqrt(L.plant.modal.stiffness_matrix()(1, 1));
    if (T > 0.0 && T > 2.0 * 3.14159265358979323846 / (10.0 * w1))
        res.warnings.emplace_back("controller.sample_period", "samples the link's first clamped mode (omega_1 = " + detail::show(w1) +
                                                                  " rad/s) fewer than 10 times a period");
    return res;
}

}  // namespace flexarm
