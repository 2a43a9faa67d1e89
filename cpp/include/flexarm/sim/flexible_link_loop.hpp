// The closed loop of the flexible link (plant.kind = "flexible_link"): the link of
// plant/flexible_link.hpp driven at the hub by the lesson's adaptive outer loop, with the core-v2
// options (saturation, sensing, sampling and delay, disturbances, stop rules).
//   e = q - q_d, q_dot_r = q_d' - lambda e, q_ddot_r = q_d'' - lambda e', s = q' - q_dot_r
//   u = J_hat q_ddot_r + b_hat q_dot_r - k_s s,   a_hat' = Proj(-Gamma Y s - sigma Gamma (a_hat - a_0))
// With a rigid drive (plant.drive = rigid) the motor loop of the two-loop law has no spring to act
// through: the hub torque is the outer loop's desired torque. With an elastic drive (the link behind an
// elastic joint) the two-loop law runs whole: the outer loop's desired joint torque tau_s,d, the virtual
// motor command theta_d = y + tau_s,d / K and the motor servo on the motor's encoder. Either way
// (J_hat, b_hat) estimate the link's rigid-body inertia and the hub friction. The sensors see the hub, q, q'
// (link_counts, link_noise), or with link.measurement = tip the tip's angle from the hub, q + w(L)/L
// (non-collocated feedback); the motor encoder sees theta (= q with a rigid drive).
// link.strain_gain adds direct strain feedback to a rigid drive's hub torque: u += k_eps EI w''(0), the
// root moment a strain gauge at the root reads (exact, read at each controller sample).
// Continuous control integrates [x, J_hat, b_hat, filter states]; sampled control holds u over each period.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "../actuator/saturation.hpp"
#include "../control/two_loop_adaptive.hpp"
#include "../core/error.hpp"
#include "../core/linalg.hpp"
#include "../core/validate.hpp"
#include "../plant/disturbance.hpp"
#include "../plant/flexible_link.hpp"
#include "../reference.hpp"
#include "../sensing/sensor.hpp"
#include "link_filters.hpp"
#include "simulate.hpp"

namespace flexarm {

/// Highest natural frequency of the simulated link on its hub (with an elastic drive: of motor, joint
/// and link, the motor free): sqrt of the largest eigenvalue of (K, M) [rad/s].
inline double highest_link_frequency(const FlexibleLink& m) {
    return std::sqrt(linalg::generalized_eigenvalues(m.stiffness_matrix(), m.mass_matrix())[m.dofs() - 1]);
}

/// Lowest non-zero natural frequency of the simulated link on its hub (with an elastic drive: of motor,
/// joint and link, the motor free; with no mode, the joint's sqrt(K (1/M_qq + 1/J_m))) [rad/s].
inline double first_link_frequency(const FlexibleLink& m) {
    return std::sqrt(std::max(linalg::generalized_eigenvalues(m.stiffness_matrix(), m.mass_matrix())[1], 0.0));
}

/// plant.modes for a flexible link: 1 to 30, or 0 (a rigid link) behind an elastic joint.
inline void validate_link_modes(const Scenario& sc) {
    const bool elastic = sc.plant.drive == "elastic";
    if (sc.plant.modes < (elastic ? 0 : 1) || sc.plant.modes > 30)
        throw ValidationError("plant.modes", std::string("must be ") + (elastic ? "0" : "1") + " to 30 for plant.kind = flexible_link" +
                                                 (elastic ? " (0: a rigid link behind the elastic joint)" : " with plant.drive = rigid") +
                                                 " (got " + std::to_string(sc.plant.modes) + ")");
}

/// The flexible link's own rules, checked when the run starts (after Scenario::validate()).
inline void validate_flexible_link(const Scenario& sc, const FlexibleLink* model = nullptr) {
    validate_link_modes(sc);
    const bool elastic = sc.plant.drive == "elastic";
    if (!elastic && (sc.initial.state[2] != sc.initial.state[0] || sc.initial.state[3] != sc.initial.state[1]))
        throw ValidationError("initial.state", "flexible_link: the drive is rigid (plant.drive = rigid), so theta = q and theta_dot = q_dot at t = 0");
    if (sc.plant.modes == 0) {  // no mode to tune a filter on by default
        if (sc.link.shaper != "none" && !(sc.link.shaper_frequency > 0.0))
            throw ValidationError("link.shaper_frequency", "must be > 0 with plant.modes = 0: a rigid link has no mode to tune the shaper on");
        if (sc.link.notch != "none" && !(sc.link.notch_frequency > 0.0))
            throw ValidationError("link.notch_frequency", "must be > 0 with plant.modes = 0: a rigid link has no mode to centre the notch on");
    }
    if (sc.link.design_modes > sc.plant.modes)
        throw ValidationError("link.design_modes", "must be at most plant.modes = " + std::to_string(sc.plant.modes) + " (0 = plant.modes; got " +
                                                       std::to_string(sc.link.design_modes) + ")");
    if (sc.link.shaper_damping >= 1.0)
        throw ValidationError("link.shaper_damping", "must be < 1: the shaper cancels an oscillatory mode (got " + detail::show(sc.link.shaper_damping) + ")");
    if (sc.link.notch != "none" && sc.link.notch_zero_damping >= sc.link.notch_pole_damping)
        throw ValidationError("link.notch_zero_damping", "must be < link.notch_pole_damping = " + detail::show(sc.link.notch_pole_damping) +
                                                             ": the filter is a notch, not a peak (got " + detail::show(sc.link.notch_zero_damping) + ")");
    if (sc.link.payload == "estimate")
        detail::inside("link.payload_initial", sc.link.payload_initial, sc.link.payload_min, sc.link.payload_max, "link.payload_bounds");
    if (!(sc.link.strain_gain > -1.0))
        throw ValidationError("link.strain_gain", "must be > -1: with k_eps <= -1 the loop's energy V = E + k_eps E_beam + k_q e^2 / 2 is "
                                                  "no longer positive definite (got " + detail::show(sc.link.strain_gain) + ")");
    if (sc.link.strain_gain != 0.0 && sc.plant.drive == "elastic")
        throw ValidationError("link.strain_gain", "must be 0 with plant.drive = elastic: strain feedback acts on the hub torque of a rigid drive");
    if (sc.link.prefilter_order > 4)
        throw ValidationError("link.prefilter_order", "must be 0 (none) to 4 (got " + std::to_string(sc.link.prefilter_order) + ")");
    if (sc.link.prefilter_order > 0 && !(sc.link.prefilter_cutoff > 0.0))
        throw ValidationError("link.prefilter_cutoff", "must be > 0 when link.prefilter_order > 0 (got " + detail::show(sc.link.prefilter_cutoff) + ")");
    const FlexibleLink own = model ? *model : FlexibleLink(sc.plant);
    const double w = highest_link_frequency(own);
    const double h = 2.0 * 3.14159265358979323846 / (20.0 * w);
    // The filters are integrated at dt with the plant: their own frequencies obey the plant's rule.
    const double two_pi = 2.0 * 3.14159265358979323846;
    if (sc.link.notch != "none" && sc.link.notch_frequency > 0.0 && sc.sim.dt > two_pi / (20.0 * sc.link.notch_frequency))
        throw ValidationError("link.notch_frequency", "must be resolved by sim.dt: dt <= 2*pi/(20*notch_frequency), so at most " +
                                                          detail::show(two_pi / (20.0 * sc.sim.dt)) + " rad/s for dt = " + detail::show(sc.sim.dt) +
                                                          " s (got " + detail::show(sc.link.notch_frequency) + ")");
    if (sc.link.prefilter_order > 0 && sc.sim.dt > two_pi / (20.0 * sc.link.prefilter_cutoff))
        throw ValidationError("link.prefilter_cutoff", "must be resolved by sim.dt: dt <= 2*pi/(20*prefilter_cutoff), so at most " +
                                                           detail::show(two_pi / (20.0 * sc.sim.dt)) + " rad/s for dt = " + detail::show(sc.sim.dt) +
                                                           " s (got " + detail::show(sc.link.prefilter_cutoff) + ")");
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
    NotchFilter notch;     ///< on the hub torque command (inactive: link.notch = none)
    Prefilter prefilter;   ///< low-pass on the (shaped) reference (inactive: order 0)
    int filter_states;     ///< 2 (notch) + prefilter order, integrated after the plant's state (and the estimates)
    bool tip_feedback;     ///< link.measurement = tip: the controller measures q + w(L)/L
    double strain_gain;    ///< k_eps: u += k_eps EI w''(0), the root moment a strain gauge reads (0: off)
    bool payload;          ///< link.payload = estimate: J_hat = J_0 + L^2 m_hat
    double J_0, L2;        ///< the known rigid-body inertia without the tip mass [kg·m²], L^2 [m²]
    Limits limits;
    double dt;
    long long steps, record_every, steps_per_sample, delay;
    double sample_period;
    IntegratorSettings integrator;  ///< sim.integrator, sim.rtol, sim.atol
    Eigen::VectorXd initial;  ///< [x (2 (r + 1)), J_hat, b_hat]

    explicit LinkLoop(const Scenario& sc)
        : plant(sc.plant), controller(sc.controller, link_adaptation(sc), sc.plant), actuator(sc.actuator), sensor(sc.sensing),
          disturbance(sc.disturbance), disturbed(!is_zero(sc.disturbance.link) || !is_zero(sc.disturbance.motor)),
          reference(sc.reference), weights(sc.link),
          design_modes(sc.link.design_modes > 0 ? static_cast<int>(sc.link.design_modes) : static_cast<int>(sc.plant.modes)),
          design_frequency(first_link_frequency(design_model(sc))),
          shaper(sc.link.shaper, sc.link.shaper_frequency > 0.0 ? sc.link.shaper_frequency : design_frequency, sc.link.shaper_damping),
          notch(make_notch(sc, design_frequency)), prefilter(static_cast<int>(sc.link.prefilter_order), sc.link.prefilter_cutoff),
          filter_states((notch.active() ? 2 : 0) + prefilter.n), tip_feedback(sc.link.measurement == "tip"),
          strain_gain(sc.link.strain_gain),
          payload(sc.link.payload == "estimate"), J_0(known_inertia(sc.plant)), L2(sc.plant.beam_length * sc.plant.beam_length),
          limits(sc.limits), dt(sc.sim.dt), steps(sc.steps()), record_every(sc.sim.record_every),
          steps_per_sample(sc.steps_per_sample()), delay(sc.controller.delay_samples),
          sample_period(static_cast<double>(sc.steps_per_sample()) * sc.sim.dt), integrator(integrator_settings(sc.sim)) {
        const int nx = plant.nx();
        initial = Eigen::VectorXd::Zero(nx + 2 + filter_states);
        initial[0] = sc.initial.state[0];
        initial[plant.r + 1] = sc.initial.state[1];
        if (plant.elastic) {
            initial[plant.theta_index()] = sc.initial.state[2];
            initial[plant.theta_index() + 1] = sc.initial.state[3];
        }
        initial[nx] = payload ? J_0 + L2 * sc.link.payload_initial : sc.initial.J_hat;
        initial[nx + 1] = sc.initial.b_hat;
        // The notch starts at rest with no torque; the prefilter at rest at the hub's initial angle.
        if (prefilter.active()) initial[nx + 2 + notch_states()] = sc.initial.state[0];
    }
    /// J_0 = J_h + rho A L^3 / 3 + J_t: the rigid-body inertia M_qq without the tip mass's m_t L^2.
    static double known_inertia(const PlantParameters& p) {
        return p.hub_inertia + p.beam_mass * p.beam_length * p.beam_length / 3.0 + p.tip_inertia;
    }
    /// The adaptation the controller runs. With link.payload = estimate, the tip-mass law
    /// m_hat' = Proj_[m_min, m_max](-gamma_m L^2 q_r'' s) in the coordinates J_hat = J_0 + L^2 m_hat: the J_hat law
    /// with gamma_J = gamma_m L^4, J_bounds = J_0 + L^2 [m_min, m_max] and a_0 = J_0 + L^2 m_hat(0) (exactly the same m_hat).
    static AdaptationParameters link_adaptation(const Scenario& sc) {
        AdaptationParameters a = sc.adaptation;
        if (sc.link.payload != "estimate") return a;
        const double J0 = known_inertia(sc.plant), L2 = sc.plant.beam_length * sc.plant.beam_length;
        a.gamma_J = sc.link.gamma_m * L2 * L2;
        a.J_min = J0 + L2 * sc.link.payload_min;
        a.J_max = J0 + L2 * sc.link.payload_max;
        a.J_nominal = J0 + L2 * sc.link.payload_initial;
        return a;
    }
    /// m_hat of an estimate J_hat [kg].
    double tip_mass_of(double J_hat) const { return (J_hat - J_0) / L2; }
    static NotchFilter make_notch(const Scenario& sc, double design_frequency) {
        NotchFilter f;
        if (sc.link.notch == "none") return f;
        f.w = sc.link.notch_frequency > 0.0 ? sc.link.notch_frequency : design_frequency;
        f.zeta_z = sc.link.notch_zero_damping;
        f.zeta_p = sc.link.notch_pole_damping;
        return f;
    }
    int notch_states() const { return notch.active() ? 2 : 0; }
    /// What the sensors see, as the joint's (q, q', theta, theta'): the hub angle, or with link.measurement = tip
    /// the tip's angle from the hub, q + w(L)/L, and its rate; the motor's angle (the same with a rigid drive).
    template <typename X>
    FlexibleJoint1::State sensed(const X& x) const {
        const int n = plant.r + 1;
        double y = x[0], yd = x[n];
        if (tip_feedback)
            for (int i = 0; i < plant.r; ++i) {
                const double a = plant.modal.phi_tip[i] / plant.geometry.length;
                y += a * x[1 + i], yd += a * x[n + 1 + i];
            }
        if (plant.elastic) return (FlexibleJoint1::State() << y, yd, x[plant.theta_index()], x[plant.theta_index() + 1]).finished();
        return (FlexibleJoint1::State() << y, yd, y, yd).finished();
    }
    bool filtered() const { return filter_states > 0; }
    bool sampled() const { return steps_per_sample > 0; }
    bool omits() const { return design_modes < plant.r; }
    /// The link as the design sees it: the plant on link.design_modes modes.
    static FlexibleLink design_model(const Scenario& sc) {
        PlantParameters p = sc.plant;
        if (sc.link.design_modes > 0 && sc.link.design_modes < p.modes) p.modes = sc.link.design_modes;
        return FlexibleLink(p);
    }
    /// What the controller tracks at t: the reference, shaped when link.shaper is on (before the prefilter).
    ReferenceSample command(double t) const { return shaper(reference, t, initial[0]); }
    /// The command after the prefilter, for prefilter state p (the shaped command when it is off).
    ReferenceSample filtered_command(const ReferenceSample& r, const double* p) const {
        if (!prefilter.active()) return r;
        double y[3];
        prefilter.outputs(p, r.q, r.q_dot, y);
        return ReferenceSample{y[0], y[1], y[2]};
    }
    /// What acts on the plant at t with the drive's torque u: d_link on the hub, d_motor on the motor (on the
    /// hub too with a rigid drive) [N·m].
    PlantInput input(double u, double t) const {
        if (!disturbed) return PlantInput{u, 0.0, 0.0};
        return PlantInput{u, flexarm::disturbance(disturbance.link, t), flexarm::disturbance(disturbance.motor, t)};
    }
};

/// Slots of the link loop's signal buffer: the profile's (with a rigid drive theta = q and elastic_torque =
/// the root moment EI w''(0); with an elastic drive the motor's theta and the joint's tau_s), the options',
/// then the link's own.
struct LinkLoopSignals {
    SignalLayout layout;
    std::size_t t, q_ref, error;
    PlantSignals plant;
    ControllerSignals controller;
    std::size_t applied_torque{kNoSlot}, saturated{kNoSlot}, q_measured{kNoSlot}, q_dot_measured{kNoSlot}, d_hub{kNoSlot};
    std::size_t d_motor{kNoSlot}, root_moment{kNoSlot}, theta_measured{kNoSlot}, theta_dot_measured{kNoSlot};
    std::size_t q_command{kNoSlot}, omitted_energy{kNoSlot}, tip_mass_hat{kNoSlot}, strain_feedback{kNoSlot};
    LinkSignals link;

    explicit LinkLoopSignals(const LinkLoop& L)
        : t(layout.add("t", "s")), q_ref(layout.add("q_ref", "rad")), error(layout.add("error", "rad")), plant(layout),
          controller(layout), link(add_options(L), L.plant) {}

    void put(std::size_t slot, double v, double* sig) const {
        if (slot != kNoSlot) sig[slot] = v;
    }
    /// The profile's plant columns of a link: (q, q', theta, theta', elastic torque).
    static PlantOutputs profile_outputs(const FlexibleLink& m, const LinkOutputs& y) {
        return {y.q, y.q_dot, y.theta, y.theta_dot, m.elastic ? y.joint_torque : y.root_moment};
    }
    /// The disturbance columns at t.
    void write_disturbance(const LinkLoop& L, double t, double* sig) const {
        if (d_hub == kNoSlot) return;
        const PlantInput in = L.input(0.0, t);
        put(d_hub, L.plant.elastic ? in.d_link : in.d_link + in.d_motor, sig);
        put(d_motor, in.d_motor, sig);
    }
    template <typename X>
    void write_plant(const LinkLoop& L, const X& x, double* sig) const {
        const LinkOutputs y = link_outputs(L.plant, x);
        plant.write(profile_outputs(L.plant, y), sig);
        link.write(L.plant, x, y, sig);
        put(root_moment, y.root_moment, sig);
        put(omitted_energy, modal_energy(L.plant, x, L.design_modes), sig);
    }

private:
    SignalLayout& add_options(const LinkLoop& L) {
        if (L.actuator.limited() || L.delay > 0 || L.notch.active()) applied_torque = layout.add("applied_torque", "N·m");
        if (L.actuator.limited()) saturated = layout.add("saturated", "1");
        if (!L.sensor.exact) {
            q_measured = layout.add("q_measured", "rad");
            q_dot_measured = layout.add("q_dot_measured", "rad/s");
            if (L.plant.elastic) {
                theta_measured = layout.add("theta_measured", "rad");
                theta_dot_measured = layout.add("theta_dot_measured", "rad/s");
            }
        }
        if (L.disturbed) d_hub = layout.add("d_hub", "N·m");  // with an elastic drive: d_link alone
        if (L.disturbed && L.plant.elastic) d_motor = layout.add("d_motor", "N·m");
        if (L.plant.elastic) root_moment = layout.add("root_moment", "N·m");
        if (L.shaper.active() || L.prefilter.active()) q_command = layout.add("q_command", "rad");
        if (L.omits()) omitted_energy = layout.add("omitted_energy", "J");
        if (L.payload) tip_mass_hat = layout.add("tip_mass_hat", "kg");
        if (L.strain_gain != 0.0) strain_feedback = layout.add("strain_feedback", "N·m");
        return layout;
    }
};

namespace detail {

/// k_eps EI w''(0): the strain feedback torque at plant state x (0 when off) [N·m].
template <typename X>
double strain_feedback(const LinkLoop& L, const X& x) {
    if (L.strain_gain == 0.0) return 0.0;
    double curvature = 0.0;
    for (int i = 0; i < L.plant.r; ++i) curvature += L.plant.modal.phi_root_curv[i] * x[1 + i];
    return L.strain_gain * L.plant.geometry.EI * curvature;
}

/// (loop, q_d(t), measurement, a_hat, strain feedback torque) => controller signals: u = the outer loop's
/// torque (plus the strain feedback) with a rigid drive, the motor servo's command with an elastic one.
inline void link_control(const LinkLoop& L, const ReferenceSample& r, const Measurement& m, const TwoLoopAdaptive::State& a_hat,
                         double strain, ControlOutput& c) {
    control(L.controller, r, m, a_hat, c);
    if (!L.plant.elastic) c.desired_torque += strain, c.motor_torque = c.desired_torque;
}

/// The recorder's figures a link summary adds: |w(L)| and the squares J_c integrates.
struct LinkSummaryTracks {
    std::size_t tip_deflection, error, effort, omitted;
    std::vector<std::size_t> eta, eta_dot;
    std::string effort_column;
};

inline LinkSummaryTracks track_link_summary(Recorder& rec, const SignalLayout& layout, const FlexibleLink& m) {
    LinkSummaryTracks k{rec.track(layout, "tip_deflection"), rec.track(layout, "error"), 0, rec.track(layout, "omitted_energy"), {}, {}, {}};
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
    const Column* c = tr.column(column);
    if (c == nullptr || c->empty()) return 0.0;
    return dt * (f.sum_sq - 0.5 * (c->front() * c->front() + c->back() * c->back()));
}

/// After the common figures: peak_deflection the largest |w(L)| / L [rad], and the link's own: its first
/// frequency on the hub and the composite index J_c of link.cost_*.
inline void finish_link_summary(Summary& sm, const Recorder& rec, const LinkSummaryTracks& k, const Trace& tr, const FlexibleLink& m,
                                const LinkControlParameters& w, double dt) {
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

/// What the runner needs of both link loops (sim/runner.hpp).
struct LinkLoopBase {
    const LinkLoop& L;
    const LinkLoopSignals& S;
    LinkSummaryTracks tracks{};
    int nx, zf, pf;  ///< the plant's states; where the notch's and the prefilter's start

    LinkLoopBase(const LinkLoop& L, const LinkLoopSignals& S, int filters_at) : L(L), S(S), nx(L.plant.nx()), zf(filters_at), pf(zf + L.notch_states()) {}
    Timing timing() const { return {L.dt, L.steps, L.record_every, L.steps_per_sample, L.limits, L.integrator}; }
    const SignalLayout& layout() const { return S.layout; }
    static SummaryColumns summary_columns() { return SummaryColumns::profile(); }
    static int joints() { return 1; }
    void stop_outputs(const Eigen::VectorXd& x, PlantOutputs* y) const { y[0] = LinkLoopSignals::profile_outputs(L.plant, link_outputs(L.plant, x)); }
    void track(Recorder& rec) { tracks = track_link_summary(rec, S.layout, L.plant); }
    void finish(Summary& sm, const Recorder& rec, const Trace& tr, long long) const { finish_link_summary(sm, rec, tracks, tr, L.plant, L.weights, L.dt); }
    /// The reference the error is taken from: the unshaped, unfiltered one.
    ReferenceSample unfiltered(const ReferenceSample& r, double t) const {
        return L.shaper.active() || L.prefilter.active() ? reference(L.reference, t) : r;
    }
};

}  // namespace detail

/// The link under continuous control: controller in every RK4 stage; X = [x, J_hat, b_hat, filter states].
struct LinkContinuousLoop : detail::LinkLoopBase {
    using State = Eigen::VectorXd;
    LinkContinuousLoop(const LinkLoop& L, const LinkLoopSignals& S) : LinkLoopBase(L, S, L.plant.nx() + 2) {}
    State initial() const { return L.initial; }
    void begin_sample(long long) const {}
    void derivative(int, double t, const State& xs, State& xd, double* out) const {
        const ReferenceSample r0 = L.command(t), r = L.filtered_command(r0, xs.data() + pf);
        const Measurement m = measure_continuous(L.sensor, L.sensed(xs));
        const TwoLoopAdaptive::State a_hat = xs.template segment<2>(nx);
        ControlOutput c;
        const double strain = detail::strain_feedback(L, xs);
        detail::link_control(L, r, m, a_hat, strain, c);
        const double u_cmd = L.notch.output(xs.data() + zf, c.motor_torque);  // = motor_torque without a notch
        const double u = apply_actuator(L.actuator, u_cmd);
        const bool sat = saturates(L.actuator, u_cmd);
        if (sat && L.controller.freeze_on_saturation) c.rate.setZero();
        link_derivative(L.plant, xs, L.input(u, t), xd);
        xd.template segment<2>(nx) = c.rate;
        if (L.notch.active()) L.notch.derivative(xs.data() + zf, c.motor_torque, xd.data() + zf);
        if (L.prefilter.active()) L.prefilter.derivative(xs.data() + pf, r0.q, xd.data() + pf);
        if (out) {
            const ReferenceSample rd = unfiltered(r, t);
            out[S.t] = t;
            out[S.q_ref] = rd.q;
            out[S.error] = xs[0] - rd.q;
            S.put(S.q_command, r.q, out);
            S.write_plant(L, xs, out);
            S.controller.write(a_hat, c, out);
            S.put(S.tip_mass_hat, L.tip_mass_of(a_hat[0]), out);
            S.put(S.strain_feedback, strain, out);
            S.put(S.applied_torque, u, out);
            S.put(S.saturated, sat ? 1.0 : 0.0, out);
            S.put(S.q_measured, m.q, out);
            S.put(S.q_dot_measured, m.q_dot, out);
            S.put(S.theta_measured, m.theta, out);
            S.put(S.theta_dot_measured, m.theta_dot, out);
            S.write_disturbance(L, t, out);
        }
    }
    void post_step(State& x) const {
        auto a_hat = x.segment<2>(nx);
        clamp_into(L.controller.box, a_hat);
    }
    void write_sample(double, const State&, double*) const {}  // derivative() wrote the sample's signals
    void write_sample_any(double, const State&, double*) const {}  // a host's state off the grid (HostContinuous): likewise
};

/// The link under sampled control: the controller runs every sample_period on the measured angle, its
/// command is held (zero-order hold), delayed by whole samples and saturated; the plant and the filters
/// (x = [plant, filter states]) integrate at dt between.
struct LinkSampledLoop : detail::LinkLoopBase {
    using PlantState = Eigen::VectorXd;
    SensorData sensor_data;
    std::vector<double> queue;
    std::size_t head{0};
    TwoLoopAdaptive::State a_hat;
    Measurement meas{};
    ReferenceSample ref{};  ///< the (shaped, filtered) command at the current controller sample
    double applied{0.0}, held{0.0};  // held: the delayed command the notch filters between samples

    LinkSampledLoop(const LinkLoop& L, const LinkLoopSignals& S)
        : LinkLoopBase(L, S, L.plant.nx()), sensor_data(L.sensor), queue(static_cast<std::size_t>(L.delay + 1), 0.0),
          a_hat(L.initial.segment<2>(L.plant.nx())) {}
    PlantState plant_initial() const {
        const int fs = L.filter_states;
        PlantState x(nx + fs);
        x.head(nx) = L.initial.head(nx);
        x.tail(fs) = L.initial.tail(fs);
        return x;
    }
    void measure(double t, const PlantState& x, double* sig) {
        ref = L.filtered_command(L.command(t), x.data() + pf);
        meas = measure_sampled(L.sensor, sensor_data, L.sensed(x), L.sample_period);
        S.put(S.q_measured, meas.q, sig);
        S.put(S.q_dot_measured, meas.q_dot, sig);
        S.put(S.theta_measured, meas.theta, sig);
        S.put(S.theta_dot_measured, meas.theta_dot, sig);
    }
    /// The built-in law on what measure() saw: u from the estimates now, then their update (unless frozen).
    void control(double, const PlantState& x, double* sig) {
        ControlOutput c;
        const double strain = detail::strain_feedback(L, x);  // the gauge, read at the sample
        detail::link_control(L, ref, meas, a_hat, strain, c);
        S.put(S.strain_feedback, strain, sig);
        const TwoLoopAdaptive::State used = a_hat;
        const bool frozen = L.controller.freeze_on_saturation && saturates(L.actuator, c.motor_torque);
        if (!frozen) sampled_update(L.controller, a_hat, c.rate, L.sample_period);
        hold(c.motor_torque, used, c, sig);
    }
    /// (commanded u, estimates in use, controller signals) => the delayed command held (a law of the
    /// caller's comes in here too: LinkExternalRun) and the controller's signals recorded.
    void hold(double u_cmd, const TwoLoopAdaptive::State& a_used, const ControlOutput& c, double* sig) {
        S.controller.write(a_used, c, sig);
        S.put(S.tip_mass_hat, L.tip_mass_of(a_used[0]), sig);
        queue[head] = u_cmd;
        head = (head + 1) % queue.size();
        held = queue[head];
        if (!L.notch.active()) {
            applied = apply_actuator(L.actuator, held);
            S.put(S.applied_torque, applied, sig);
            S.put(S.saturated, saturates(L.actuator, held) ? 1.0 : 0.0, sig);
        }
    }
    void plant_derivative(int, double ts, const PlantState& xs, PlantState& xd) const {
        double u = applied;
        if (L.notch.active()) {
            u = apply_actuator(L.actuator, L.notch.output(xs.data() + zf, held));
            L.notch.derivative(xs.data() + zf, held, xd.data() + zf);
        }
        link_derivative(L.plant, xs, L.input(u, ts), xd);
        if (L.prefilter.active()) L.prefilter.derivative(xs.data() + pf, L.command(ts).q, xd.data() + pf);
    }
    void write_sample(double t, const PlantState& x, double* sig) const {
        const ReferenceSample r = L.filtered_command(L.command(t), x.data() + pf), rd = unfiltered(r, t);
        if (L.notch.active()) {  // the notch filters the held command continuously: the hub torque moves within a sample
            const double u_cmd = L.notch.output(x.data() + zf, held);
            S.put(S.applied_torque, apply_actuator(L.actuator, u_cmd), sig);
            S.put(S.saturated, saturates(L.actuator, u_cmd) ? 1.0 : 0.0, sig);
        }
        sig[S.t] = t;
        sig[S.q_ref] = rd.q;
        sig[S.error] = x[0] - rd.q;
        S.put(S.q_command, r.q, sig);
        S.write_plant(L, x, sig);
        S.write_disturbance(L, t, sig);
    }
};

/// The link alone under a torque the caller holds over each step (`torque`: on the hub with a rigid
/// drive, on the motor with an elastic one) and the scenario's disturbances plus the caller's
/// `d_link`, `d_motor`: a sampled loop without a controller, every step a sample (the plant FMU, fmu/,
/// steps it with HostSampled; run_sampled gives its trace under a constant torque).
struct LinkPlantLoop : detail::LinkLoopBase {
    using PlantState = Eigen::VectorXd;
    double torque{0.0}, d_link{0.0}, d_motor{0.0};

    LinkPlantLoop(const LinkLoop& L, const LinkLoopSignals& S) : LinkLoopBase(L, S, L.plant.nx()) {}
    Timing timing() const { return {L.dt, L.steps, L.record_every, 1, L.limits, IntegratorSettings{}}; }
    PlantState plant_initial() const { return L.initial.head(nx); }
    void measure(double, const PlantState&, double*) const {}
    void control(double, const PlantState&, double* sig) const { S.put(S.applied_torque, torque, sig); }
    PlantInput input(double t) const {
        PlantInput in = L.input(torque, t);
        in.d_link += d_link;
        in.d_motor += d_motor;
        return in;
    }
    void plant_derivative(int, double t, const PlantState& x, PlantState& xd) const { link_derivative(L.plant, x, input(t), xd); }
    void write_sample(double t, const PlantState& x, double* sig) const {
        sig[S.t] = t;
        S.write_plant(L, x, sig);
        if (S.d_hub == kNoSlot) return;
        const PlantInput in = input(t);
        S.put(S.d_hub, L.plant.elastic ? in.d_link : in.d_link + in.d_motor, sig);
        S.put(S.d_motor, in.d_motor, sig);
    }
};

namespace detail {
/// What a link run adds to the runner's result: the payload figures and the sample-period warning.
inline void finish_link_result(const Scenario& sc, const LinkLoop& L, Result& res) {
    if (L.payload && res.summary.link) {
        res.summary.link->payload = true;
        res.summary.link->tip_mass_hat_final = L.tip_mass_of(res.summary.J_hat_final);
        res.summary.link->tip_mass_error = res.summary.link->tip_mass_hat_final - sc.plant.tip_mass;
    }
    const double T = sc.controller.sample_period;
    const double w1 = L.plant.r > 0 ? L.plant.modal.omega[0] : first_link_frequency(L.plant);
    if (T > 0.0 && T > 2.0 * 3.14159265358979323846 / (10.0 * w1))
        res.warnings.emplace_back("controller.sample_period", std::string("samples the ") + (L.plant.r > 0 ? "link's first clamped mode" : "joint's mode") +
                                                                  " (omega_1 = " + detail::show(w1) + " rad/s) fewer than 10 times a period");
}
}  // namespace detail

/// The link's sampled loop under a law of the caller's (ExternalRun, sim/simulate.hpp): the measurement
/// of the hub (or tip) and motor, the shaped and filtered command, the command u on the hub (rigid
/// drive) or the motor (elastic drive) held, delayed, notch-filtered and saturated as the built-in one.
/// link.strain_gain must be 0: the gauge's feedback is the built-in law's.
#ifdef FLEXARM_COMPILED_CORE
std::unique_ptr<ExternalRun> link_external_run(const Scenario& sc);
#else
inline std::unique_ptr<ExternalRun> link_external_run(const Scenario& sc);
#endif

#if !defined(FLEXARM_COMPILED_CORE) || defined(FLEXARM_COMPILING_LINK_LOOP)
namespace detail {
class LinkExternalRun final : public ExternalRun {
public:
    explicit LinkExternalRun(const Scenario& sc) : sc_(sc), L_(checked(sc_)), S_(L_), loop_(L_, S_), run_(loop_) {}
    int joints() const override { return 1; }
    std::vector<std::string> estimate_names() const override { return {"J_hat", "b_hat"}; }
    bool done() const override { return run_.done(); }
    double time() const override { return run_.time(); }
    std::vector<double> measurement() const override {
        const Measurement& m = loop_.meas;
        return {m.q, m.q_dot, m.theta, m.theta_dot};
    }
    std::vector<double> reference() const override { return {loop_.ref.q, loop_.ref.q_dot, loop_.ref.q_ddot}; }
    /// The adaptation as the loop runs it (with link.payload = estimate in the coordinates J_hat = J_0 + L^2 m_hat).
    std::vector<std::pair<std::string, std::vector<double>>> parameters() const override {
        const TwoLoopAdaptive& c = L_.controller;
        const int nx = L_.plant.nx();
        return {{"lambda", {c.lambda}},
                {"k_s", {c.k_s}},
                {"gamma", {c.gamma_J, c.gamma_b}},
                {"leakage", {c.sigma}},
                {"nominal_estimates", {c.J_0, c.b_0}},
                {"initial_estimates", {L_.initial[nx], L_.initial[nx + 1]}},
                {"estimate_min", {c.box.lo[0], c.box.lo[1]}},
                {"estimate_max", {c.box.hi[0], c.box.hi[1]}}};
    }
    void advance(const double* u, const double* filtered_error, const double* desired_torque, const double* estimates) override {
        ControlOutput c;
        c.filtered_error = filtered_error[0];
        c.desired_torque = desired_torque[0];
        c.motor_torque = u[0];
        TwoLoopAdaptive::State a;
        a << estimates[0], estimates[1];
        loop_.hold(u[0], a, c, run_.signals());
        run_.advance();
    }
    Result finish() override {
        Result res = run_.finish();
        finish_link_result(sc_, L_, res);
        return res;
    }

private:
    static const Scenario& checked(const Scenario& sc) {
        validate_link_modes(sc);  // before the model is built on them
        if (sc.link.strain_gain != 0.0)
            throw ValidationError("link.strain_gain", "must be 0 with a controller of your own (the strain feedback is the built-in law's; got " +
                                                          detail::show(sc.link.strain_gain) + ")");
        validate_flexible_link(sc);
        return sc;
    }
    Scenario sc_;
    LinkLoop L_;
    LinkLoopSignals S_;
    LinkSampledLoop loop_;
    SampledRunner<LinkSampledLoop> run_;
};
}  // namespace detail

#ifndef FLEXARM_COMPILED_CORE
inline
#endif
std::unique_ptr<ExternalRun> link_external_run(const Scenario& sc) {
    if (sc.controller.sample_period <= 0.0)
        throw ValidationError("controller.sample_period", "must be > 0 for a controller of your own (it runs sampled)");
    return std::make_unique<detail::LinkExternalRun>(sc);
}

/// Runs a validated flexible-link scenario (continuous or sampled, as the scenario says). Inline, or
/// with FLEXARM_COMPILED_CORE compiled once where FLEXARM_COMPILING_LINK_LOOP is defined.
#ifndef FLEXARM_COMPILED_CORE
inline
#endif
Result simulate_flexible_link(const Scenario& sc) {
    validate_link_modes(sc);  // before the model is built on them
    const LinkLoop L(sc);
    validate_flexible_link(sc, &L.plant);
    const LinkLoopSignals S(L);
    Result res;
    if (L.sampled()) {
        LinkSampledLoop loop(L, S);
        res = run_sampled(loop);
    } else {
        LinkContinuousLoop loop(L, S);
        res = run_continuous(loop);
    }
    detail::finish_link_result(sc, L, res);
    return res;
}
#endif

}  // namespace flexarm
