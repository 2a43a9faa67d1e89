// The closed loop of plant, sensing, controller and actuator, built once from a validated scenario.
//   continuous: the controller is evaluated in every RK4 stage and its estimates are integrated
//               with the plant (state [q, q', theta, theta', J_hat, b_hat]) — the golden semantics.
//   sampled:    the controller runs every sample_period = m dt on a measurement, its command is held
//               (zero-order hold), delayed by delay_samples whole samples, and the plant alone
//               integrates at dt between samples.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "../actuator/saturation.hpp"
#include "../control/backstepping.hpp"
#include "../control/stiffness_estimator.hpp"
#include "../control/two_loop_adaptive.hpp"
#include "../core/parameters.hpp"
#include "../plant/disturbance.hpp"
#include "../plant/flexible_joint_1.hpp"
#include "../reference.hpp"
#include "../sensing/sensor.hpp"
#include "runner.hpp"
#include "signals.hpp"

namespace flexarm {

/// Model of the whole loop.
struct LoopModel {
    using Plant = FlexibleJoint1;
    using Controller = TwoLoopAdaptive;
    static constexpr int nx = Plant::nx + Controller::nx;
    using State = Eigen::Matrix<double, nx, 1>;

    Plant plant;
    Controller controller;
    Actuator actuator;
    Sensor sensor;
    DisturbanceParameters disturbance;
    bool disturbed;
    ReferenceParameters reference;
    Limits limits;
    double dt;
    long long steps;             ///< N
    long long record_every;      ///< the trace keeps every this-th sample and the last
    long long steps_per_sample;  ///< m; 0 = continuous
    long long delay;             ///< whole samples
    double sample_period;        ///< T = m dt [s]
    IntegratorSettings integrator;  ///< sim.integrator, sim.rtol, sim.atol
    State initial;               ///< [q, q', theta, theta', J_hat, b_hat] at t = 0
    bool estimate_stiffness;     ///< adaptation.stiffness = "estimate": K_hat replaces the model's K
    StiffnessEstimator estimator;
    bool backstepping_on;        ///< controller.inner_loop = "backstepping"
    Backstepping backstepping;
    ControllerParameters controller_settings;  ///< [controller], for the laws of other controller kinds (control/registry.hpp)
    AdaptationParameters adaptation_settings;  ///< [adaptation], likewise

    explicit LoopModel(const Scenario& sc)
        : plant(sc.plant), controller(sc.controller, sc.adaptation, sc.plant), actuator(sc.actuator), sensor(sc.sensing),
          disturbance(sc.disturbance), disturbed(!is_zero(sc.disturbance.link) || !is_zero(sc.disturbance.motor)),
          reference(sc.reference), limits(sc.limits), dt(sc.sim.dt), steps(sc.steps()), record_every(sc.sim.record_every), steps_per_sample(sc.steps_per_sample()),
          delay(sc.controller.delay_samples), sample_period(static_cast<double>(sc.steps_per_sample()) * sc.sim.dt),
          integrator(integrator_settings(sc.sim)),
          estimate_stiffness(sc.adaptation.stiffness == "estimate"),
          estimator{sc.adaptation.gamma_K, sc.adaptation.stiffness_filter, controller.J_m, controller.b_m, sc.initial.state[3]},
          backstepping_on(sc.controller.inner_loop == "backstepping"), backstepping(sc.controller, sc.adaptation, sc.plant),
          controller_settings(sc.controller), adaptation_settings(sc.adaptation) {
        const auto& s0 = sc.initial.state;
        initial << s0[0], s0[1], s0[2], s0[3], sc.initial.J_hat, sc.initial.b_hat;
    }

    bool sampled() const { return steps_per_sample > 0; }
};

constexpr std::size_t kNoSlot = std::numeric_limits<std::size_t>::max();

/// Every slot of the loop's signal buffer. Optional signals are registered only when their option
/// is on, so a profile run records exactly the profile's columns.
struct LoopSignals {
    SignalLayout layout;
    std::size_t t, q_ref, error;
    PlantSignals plant;
    ControllerSignals controller;
    std::size_t applied_torque{kNoSlot}, saturated{kNoSlot};
    std::size_t q_measured{kNoSlot}, q_dot_measured{kNoSlot}, theta_measured{kNoSlot}, theta_dot_measured{kNoSlot};
    std::size_t d_link{kNoSlot}, d_motor{kNoSlot};
    std::size_t K_hat{kNoSlot};
    std::size_t rho_hat{kNoSlot}, beta_hat{kNoSlot}, z2{kNoSlot};

    explicit LoopSignals(const LoopModel& L)
        : t(layout.add("t", "s")), q_ref(layout.add("q_ref", "rad")), error(layout.add("error", "rad")), plant(layout), controller(layout) {
        if (L.actuator.limited() || L.delay > 0) applied_torque = layout.add("applied_torque", "N·m");
        if (L.actuator.limited()) saturated = layout.add("saturated", "1");
        if (!L.sensor.exact) {
            q_measured = layout.add("q_measured", "rad");
            q_dot_measured = layout.add("q_dot_measured", "rad/s");
            theta_measured = layout.add("theta_measured", "rad");
            theta_dot_measured = layout.add("theta_dot_measured", "rad/s");
        }
        if (L.disturbed) {
            d_link = layout.add("d_link", "N·m");
            d_motor = layout.add("d_motor", "N·m");
        }
        if (L.estimate_stiffness) K_hat = layout.add("K_hat", "N·m/rad");
        if (L.backstepping_on) {
            rho_hat = layout.add("rho_hat", "1/(kg·m²)");
            beta_hat = layout.add("beta_hat", "1/s");
            z2 = layout.add("z2", "N·m/s");
        }
    }
    void put(std::size_t slot, double v, double* sig) const {
        if (slot != kNoSlot) sig[slot] = v;
    }
    /// (measurement) => the measured-signal slots, when sensing is on.
    void write_measurement(const Measurement& m, double* sig) const {
        put(q_measured, m.q, sig);
        put(q_dot_measured, m.q_dot, sig);
        put(theta_measured, m.theta, sig);
        put(theta_dot_measured, m.theta_dot, sig);
    }
};

/// (loop, t) => the disturbance torques acting at t.
inline PlantInput disturbance_input(const LoopModel& L, double t, double u) {
    PlantInput in{u, 0.0, 0.0};
    if (L.disturbed) {
        in.d_link = disturbance(L.disturbance.link, t);
        in.d_motor = disturbance(L.disturbance.motor, t);
    }
    return in;
}

/// The controller's and actuator's signals at one evaluation.
inline void write_loop_signals(const LoopSignals& S, const TwoLoopAdaptive::State& a_hat, const ControlOutput& c, double u, bool sat,
                               const Measurement& m, const PlantInput& in, double* sig) {
    S.controller.write(a_hat, c, sig);
    S.put(S.applied_torque, u, sig);
    S.put(S.saturated, sat ? 1.0 : 0.0, sig);
    S.write_measurement(m, sig);
    S.put(S.d_link, in.d_link, sig);
    S.put(S.d_motor, in.d_motor, sig);
}

/// The lesson's law with the model's K: the controller's state is [J_hat, b_hat].
struct TwoLoopLaw {
    static constexpr int nx = TwoLoopAdaptive::nx;
    using State = TwoLoopAdaptive::State;
    using Output = ControlOutput;
    const LoopModel& L;
    State initial() const { return L.initial.template tail<2>(); }
    void control(double, const ReferenceSample& r, const Measurement& m, const State& a, Output& c) const {
        flexarm::control(L.controller, r, m, a, c);
    }
    static ControlOutput& servo(Output& c) { return c; }
    bool freezes() const { return L.controller.freeze_on_saturation; }
    template <typename R>
    void rates(double, const State&, const Output& c, double, const Measurement&, R&& adot) const {
        adot = c.rate;
    }
    static TwoLoopAdaptive::State estimates(const State& a) { return a; }
    void write(const LoopSignals&, const State&, const Output&, double*) const {}
    template <typename A>
    void post_step(A&& a) const {
        clamp_into(L.controller.box, a);
    }
};

/// The lesson's law with the stiffness estimate (adaptation.stiffness = "estimate"): the controller's
/// state is [J_hat, b_hat, K_hat, H[u], H[theta'], H[theta - q]].
struct StiffnessEstimatingLaw {
    static constexpr int nx = TwoLoopAdaptive::nx + StiffnessEstimator::nx;
    using State = Eigen::Matrix<double, nx, 1>;
    using Output = ControlOutput;
    const LoopModel& L;
    State initial() const {
        State a;
        a << L.initial.template tail<2>(), L.estimator.initial(L.controller.K);
        return a;
    }
    void control(double, const ReferenceSample& r, const Measurement& m, const State& a, Output& c) const {
        const TwoLoopAdaptive::State a_hat = a.template head<2>();
        flexarm::control(L.controller, a[2 + StiffnessEstimator::kKHat], r, m, a_hat, c);
    }
    static ControlOutput& servo(Output& c) { return c; }
    bool freezes() const { return L.controller.freeze_on_saturation; }
    template <typename R>
    void rates(double t, const State& a, const Output& c, double u, const Measurement& m, R&& adot) const {
        const StiffnessEstimator::State e = a.template tail<StiffnessEstimator::nx>();
        StiffnessEstimator::State edot;
        L.estimator.derivative(t, e, u, m.theta_dot, m.theta - m.q, edot);
        adot << c.rate, edot;
    }
    static TwoLoopAdaptive::State estimates(const State& a) { return a.template head<2>(); }
    void write(const LoopSignals& S, const State& a, const Output&, double* sig) const { S.put(S.K_hat, a[2 + StiffnessEstimator::kKHat], sig); }
    template <typename A>
    void post_step(A&& a) const {
        auto a_hat = a.template head<2>();
        clamp_into(L.controller.box, a_hat);
    }
};

/// The backstepping inner loop (controller.inner_loop = "backstepping"): the controller's state is
/// [J_hat, b_hat, rho_hat, beta_hat]. No projection and no freeze: the proof needs smooth update laws,
/// and V' <= 0 keeps every estimate bounded.
struct BacksteppingLaw {
    static constexpr int nx = Backstepping::nx;
    using State = Backstepping::State;
    using Output = BacksteppingOutput;
    const LoopModel& L;
    State initial() const { return Backstepping::initial(L.initial[4], L.initial[5]); }
    void control(double t, const ReferenceSample&, const Measurement& m, const State& a, Output& b) const {
        backstepping_control(L.backstepping, reference_derivatives(L.reference, t), m, a, b);
    }
    static ControlOutput& servo(Output& b) { return b.c; }
    bool freezes() const { return false; }
    template <typename R>
    void rates(double, const State&, const Output& b, double, const Measurement&, R&& adot) const {
        adot << b.c.rate[0], b.c.rate[1], b.rho_rate, b.beta_rate;
    }
    static TwoLoopAdaptive::State estimates(const State& a) { return a.template head<2>(); }
    void write(const LoopSignals& S, const State& a, const Output& b, double* sig) const {
        S.put(S.rho_hat, a[2], sig);
        S.put(S.beta_hat, a[3], sig);
        S.put(S.z2, b.z2, sig);
    }
    template <typename A>
    void post_step(A&&) const {}
};

/// The closed loop's state under continuous control with a law: [q, q', theta, theta', the law's state].
template <typename Law>
using JointLoopState = Eigen::Matrix<double, FlexibleJoint1::nx + Law::nx, 1>;

/// (loop, law, t, q_d(t), X) => X' under continuous control. When `sig` is given it receives the
/// signals at (t, X); `saturated_out` whether the command saturates there.
template <typename Law>
inline void joint_derivative(const LoopModel& L, const LoopSignals& S, const Law& law, double t, const ReferenceSample& r,
                             const JointLoopState<Law>& X, JointLoopState<Law>& Xdot, double* sig = nullptr, bool* saturated_out = nullptr) {
    const FlexibleJoint1::State xp = X.template head<4>();
    const typename Law::State a = X.template tail<Law::nx>();
    const Measurement m = measure_continuous(L.sensor, xp);
    typename Law::Output out;
    law.control(t, r, m, a, out);
    ControlOutput& c = Law::servo(out);
    const double u = apply_actuator(L.actuator, c.motor_torque);
    const bool sat = saturates(L.actuator, c.motor_torque);
    if (sat && law.freezes()) c.rate.setZero();
    const PlantInput in = disturbance_input(L, t, u);
    FlexibleJoint1::State xpdot;
    plant_derivative(L.plant, xp, in, xpdot);
    Xdot.template head<4>() = xpdot;
    law.rates(t, a, out, u, m, Xdot.template tail<Law::nx>());
    if (sig) {
        write_loop_signals(S, Law::estimates(a), c, u, sat, m, in, sig);
        law.write(S, a, out, sig);
    }
    if (saturated_out) *saturated_out = sat;
}

/// (loop, t, q_d(t), X[6]) => X'[6] under continuous control with the lesson's law.
inline void loop_derivative(const LoopModel& L, const LoopSignals& S, double t, const ReferenceSample& r, const LoopModel::State& X,
                            LoopModel::State& Xdot, double* sig = nullptr, bool* saturated_out = nullptr) {
    joint_derivative(L, S, TwoLoopLaw{L}, t, r, X, Xdot, sig, saturated_out);
}

/// What the runner needs of every one-joint loop (sim/runner.hpp).
struct JointLoopBase {
    const LoopModel& L;
    const LoopSignals& S;
    Timing timing() const { return {L.dt, L.steps, L.record_every, L.steps_per_sample, L.limits, L.integrator}; }
    const SignalLayout& layout() const { return S.layout; }
    static SummaryColumns summary_columns() { return SummaryColumns::profile(); }
    static int joints() { return 1; }
    template <typename X>
    void stop_outputs(const X& x, PlantOutputs* y) const {
        y[0] = plant_outputs(L.plant, x.template head<4>());
    }
    void track(Recorder&) const {}
    void finish(Summary&, const Recorder&, const Trace&, long long) const {}
    /// The signals of a sample computed from the plant state: t, q_d, e and the plant's.
    template <typename X>
    void write_plant_sample(double t, double q_ref, const X& x, double* sig) const {
        sig[S.t] = t;
        sig[S.q_ref] = q_ref;
        sig[S.error] = x[0] - q_ref;
        S.plant.write(plant_outputs(L.plant, x.template head<4>()), sig);
    }
};

/// The one joint under continuous control with a law: the golden semantics. The reference at t_k,
/// t_k + dt/2 and t_k + dt comes from one grid of half steps: a sin/cos pair per sine every 32 steps,
/// angle addition from that exact anchor in between (no drift).
template <typename Law>
struct JointContinuousLoop : JointLoopBase {
    using State = JointLoopState<Law>;
    Law law;
    ReferenceGrid grid;
    ReferenceSample r0, rh, r1;

    JointContinuousLoop(const LoopModel& L, const LoopSignals& S) : JointLoopBase{L, S}, law{L}, grid(L.reference, L.dt), r0(grid.at(0)) {}
    State initial() const {
        State x;
        x << L.initial.template head<4>(), law.initial();
        return x;
    }
    void begin_sample(long long k) {
        if (k > 0) r0 = r1;
        if (k == L.steps) return;
        rh = grid.at(2 * k + 1);
        r1 = grid.at(2 * k + 2);
    }
    void derivative(int stage, double t, const State& x, State& xdot, double* sig) const {
        if (stage == kAnyStage)  // dopri5: any t
            joint_derivative(L, S, law, t, reference(L.reference, t), x, xdot, sig);
        else
            joint_derivative(L, S, law, t, stage == 0 ? r0 : (stage == 3 ? r1 : rh), x, xdot, sig);
    }
    void post_step(State& x) const { law.post_step(x.template tail<Law::nx>()); }
    void write_sample(double t, const State& x, double* sig) const { write_plant_sample(t, r0.q, x, sig); }
    /// A host's state off the grid (HostContinuous): the reference at t itself.
    void write_sample_any(double t, const State& x, double* sig) const { write_plant_sample(t, reference(L.reference, t).q, x, sig); }
};

/// The one joint under sampled control: at each controller sample the sensors measure, a law (the
/// built-in one, another kind's, or a caller's through hold()) commands u, the command is delayed by
/// whole samples, saturated and held while the plant integrates at dt. The law's estimates advance
/// once per sample, a_hat + T a_hat' then its post_step (the projection), unless frozen.
template <typename Law>
struct JointSampledLoopWith : JointLoopBase {
    using PlantState = FlexibleJoint1::State;
    SensorData sensor_data;
    std::vector<double> queue;  ///< delay line: the command of sample j acts from sample j + delay on; zero before
    std::size_t head{0};
    double applied{0.0};
    Measurement meas{};     ///< at the current controller sample
    ReferenceSample ref{};  ///< q_d, q_d', q_d'' there
    Law law;
    typename Law::State a_hat;  ///< the law's estimates
    typename Law::Output out{};

    JointSampledLoopWith(const LoopModel& L, const LoopSignals& S)
        : JointLoopBase{L, S}, sensor_data(L.sensor), queue(static_cast<std::size_t>(L.delay + 1), 0.0), law{L}, a_hat(law.initial()) {}
    PlantState plant_initial() const { return L.initial.template head<4>(); }
    void measure(double t, const PlantState& x, double* sig) {
        ref = reference(L.reference, t);
        meas = measure_sampled(L.sensor, sensor_data, x, L.sample_period);
        S.write_measurement(meas, sig);
    }
    /// (commanded u, estimates in use, controller signals) => the held command and its signals.
    void hold(double u_cmd, const TwoLoopAdaptive::State& a_used, const ControlOutput& c, double* sig) {
        S.controller.write(a_used, c, sig);
        queue[head] = u_cmd;
        head = (head + 1) % queue.size();
        const double u_delayed = queue[head];  // the oldest entry: delay samples ago
        applied = apply_actuator(L.actuator, u_delayed);
        S.put(S.applied_torque, applied, sig);
        S.put(S.saturated, saturates(L.actuator, u_delayed) ? 1.0 : 0.0, sig);
    }
    /// The law: u from the estimates now, then the estimates' update (unless frozen).
    void control(double t, const PlantState&, double* sig) {
        law.control(t, ref, meas, a_hat, out);
        ControlOutput& c = Law::servo(out);
        const bool frozen = law.freezes() && saturates(L.actuator, c.motor_torque);
        const typename Law::State used = a_hat;
        if (!frozen) {
            typename Law::State rate;
            law.rates(t, a_hat, out, c.motor_torque, meas, rate);
            a_hat += L.sample_period * rate;
            law.post_step(a_hat);
        }
        hold(c.motor_torque, Law::estimates(used), c, sig);
        law.write(S, used, out, sig);
    }
    void plant_derivative(int, double t, const PlantState& x, PlantState& xdot) const {
        flexarm::plant_derivative(L.plant, x, disturbance_input(L, t, applied), xdot);
    }
    void write_sample(double t, const PlantState& x, double* sig) const {
        write_plant_sample(t, reference(L.reference, t).q, x, sig);
        if (L.disturbed) {
            const PlantInput in = disturbance_input(L, t, applied);
            S.put(S.d_link, in.d_link, sig);
            S.put(S.d_motor, in.d_motor, sig);
        }
    }
};

/// The one joint under sampled control with the lesson's law (and a caller's law through hold()).
using JointSampledLoop = JointSampledLoopWith<TwoLoopLaw>;

/// The one-joint plant alone under a torque the caller holds over each step (`torque`, on the rotor)
/// and the scenario's disturbances plus the caller's `d_link`, `d_motor`: a sampled loop without a
/// controller, every step a sample (the plant FMU, fmu/, steps it with HostSampled).
struct JointPlantLoop : JointLoopBase {
    using PlantState = FlexibleJoint1::State;
    double torque{0.0}, d_link{0.0}, d_motor{0.0};

    JointPlantLoop(const LoopModel& L, const LoopSignals& S) : JointLoopBase{L, S} {}
    Timing timing() const { return {L.dt, L.steps, L.record_every, 1, L.limits, IntegratorSettings{}}; }
    PlantState plant_initial() const { return L.initial.template head<4>(); }
    void measure(double, const PlantState&, double*) const {}
    void control(double, const PlantState&, double*) const {}
    PlantInput input(double t) const {
        PlantInput in = disturbance_input(L, t, torque);
        in.d_link += d_link;
        in.d_motor += d_motor;
        return in;
    }
    void plant_derivative(int, double t, const PlantState& x, PlantState& xd) const { flexarm::plant_derivative(L.plant, x, input(t), xd); }
    void write_sample(double t, const PlantState& x, double* sig) const { write_plant_sample(t, 0.0, x, sig); }
};

}  // namespace flexarm
