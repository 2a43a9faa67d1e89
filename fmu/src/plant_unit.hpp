// flexarm_plant: the one-joint elastic-joint plant alone (plant/flexible_joint_1.hpp).
//   inputs   applied_torque u [N·m] (held over a communication step), d_link, d_motor [N·m]
//            (added to the disturbance.* torques of the parameters)
//   outputs  q, q_dot, theta, theta_dot, elastic_torque (the plant's signal registry)
// Co-simulation: classical RK4 at sim.dt with the inputs held, exactly as the core's sampled loop
// integrates the plant between controller samples, then the stop rules of limits.*.
// Model exchange: the states [q, q_dot, theta, theta_dot] and plant_derivative().
#pragma once

#include <array>
#include <optional>

#include "table.hpp"

namespace flexarm::fmu {

class PlantUnit : public Unit {
public:
    using XP = FlexibleJoint1::State;

    PlantUnit() {
        add_time();
        SignalLayout layout;
        const PlantSignals slots(layout);
        const std::size_t state_slot[4] = {slots.q, slots.q_dot, slots.theta, slots.theta_dot};
        for (std::size_t i = 0; i < layout.size(); ++i) {
            add_signal(Causality::output, layout.names()[i], layout.units()[i], signal_doc(layout.names()[i]), &out_[i]);
            for (int s = 0; s < 4; ++s)
                if (state_slot[s] == i) {
                    vars.back().state = true;
                    state_vr_[s] = static_cast<int>(vars.size()) - 1;
                }
        }
        slots_ = {slots.q, slots.q_dot, slots.theta, slots.theta_dot, slots.elastic_torque};
        add_signal(Causality::input, "applied_torque", "N·m", "Motor torque acting on the rotor (held over a communication step).", &u_, true);
        add_signal(Causality::input, "d_link", "N·m", "Link-side disturbance torque, added to the disturbance.link_* torque.", &d_link_, true);
        add_signal(Causality::input, "d_motor", "N·m", "Motor-side disturbance torque, added to the disturbance.motor_* torque.", &d_motor_, true);
        static const char* der_names[] = {"der(q)", "der(q_dot)", "der(theta)", "der(theta_dot)"};
        static const char* der_units[] = {"rad/s", "rad/s²", "rad/s", "rad/s²"};
        static const char* der_docs[] = {"Time derivative of q (= q_dot).", "Link acceleration q''.", "Time derivative of theta (= theta_dot).",
                                         "Motor acceleration theta''."};
        for (int s = 0; s < 4; ++s) {
            add_signal(Causality::local, der_names[s], der_units[s], der_docs[s], &xdot_[s]);
            vars.back().derivative_of = state_vr_[s];
        }
        ParameterBuilder b(vars, sc_);
        b.add_table(
            [](const Field& f) {
                const std::string s = f.section, k = key_of(f);
                return s == "plant" || s == "disturbance" || s == "limits" || k == "initial.state" || k == "sim.dt";
            },
            [](const Field&, std::optional<double>&) {});
    }

    const char* model_name() const override { return "flexarm_plant"; }
    const char* description() const override { return "flexarm: the one-joint elastic-joint plant (lesson section 4, core v2 options)"; }
    bool model_exchange() const override { return true; }
    std::size_t state_count() const override { return 4; }

    void initialize(double t0) override {
        Scenario run = sc_;
        run.sim.t_final = run.sim.dt;
        run.validate();
        require_kind("plant.kind", run.plant.kind, "flexible_joint_1");
        model_.emplace(run.plant);
        disturbance_ = run.disturbance;
        limits_ = run.limits;
        rules_ = active_stop_rules(limits_);
        dt_ = run.sim.dt;
        t0_ = t0;
        k_ = 0;
        for (int i = 0; i < 4; ++i) x_[i] = run.initial.state[static_cast<std::size_t>(i)];
        time = t0;
        stopped_ = false;
        write_outputs();
        initialized = true;
    }

    void do_step(double t, double h) override {
        if (stopped_) throw StepError("the run has stopped; no further steps");
        if (std::fabs(t - now()) > 1e-6 * dt_)
            throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(now()) + " s");
        const StepPlan plan = plan_step(h, dt_, "sim.dt");
        for (long long i = 0; i < plan.whole; ++i) advance(dt_, false, 0.0);
        if (plan.rest > 0.0) advance(t + h - now(), true, t + h);
        time = now();
        write_outputs();
    }

    void update_outputs() override {
        if (model_) write_outputs();
    }

    void save(StateWriter& w) const override {
        for (int i = 0; i < 4; ++i) w.put(x_[i]);
        w.put(t0_);
        w.put(k_);
        w.put(time);
        w.put(stopped_);
    }
    void load(StateReader& r) override {
        for (int i = 0; i < 4; ++i) r.get(x_[i]);
        r.get(t0_);
        r.get(k_);
        r.get(time);
        r.get(stopped_);
        write_outputs();
    }

    void get_states(double* x) const override {
        for (int i = 0; i < 4; ++i) x[i] = x_[i];
    }
    void set_states(const double* x) override {
        for (int i = 0; i < 4; ++i) x_[i] = x[i];
        write_outputs();
    }
    void set_time(double t) override {
        time = t;
        if (model_) write_outputs();
    }
    void get_derivatives(double* xd) override {
        if (!model_) throw StepError("derivatives are available after initialization");
        write_outputs();
        for (int i = 0; i < 4; ++i) xd[i] = xdot_[i];
    }
    bool next_time_event(double t, double& next) const override {
        // The disturbance steps switch on at their step times: a host's solver should stop there.
        bool any = false;
        for (const DisturbanceSide* d : {&disturbance_.link, &disturbance_.motor})
            if (d->step != 0.0 && d->step_time > t && (!any || d->step_time < next)) {
                next = d->step_time;
                any = true;
            }
        return any;
    }

private:
    double now() const { return t0_ + static_cast<double>(k_) * dt_; }

    /// One RK4 step of length hs from now(), the inputs held, then the stop rules. A step off the
    /// grid (`off_grid`) ends at `end` and starts the grid there.
    void advance(double hs, bool off_grid, double end) {
        auto f = [&](int, double ts, const XP& xs, XP& xd) { plant_derivative(*model_, xs, input(ts), xd); };
        const double ts = now();
        rk4_step(f, ts, x_, hs, w_, next_);
        if (const char* why = stop_reason(next_)) {
            stopped_ = true;
            time = ts;
            write_outputs();
            throw Stopped(std::string(why) + " at t = " + number_text(ts + hs) + " s", ts);
        }
        x_ = next_;
        if (off_grid) {
            t0_ = end;
            k_ = 0;
        } else {
            ++k_;
        }
    }

    PlantInput input(double t) const {
        return {u_, disturbance(disturbance_.link, t) + d_link_, disturbance(disturbance_.motor, t) + d_motor_};
    }

    const char* stop_reason(const XP& x) {
        for (int i = 0; i < 4; ++i)
            if (!std::isfinite(x[i])) return "diverged: non-finite state";
        const PlantOutputs y = plant_outputs(*model_, x);
        for (const StopRule* r : rules_)
            if (r->violated(limits_, y)) {
                reason_ = std::string(r->status) + ": " + r->reason;
                return reason_.c_str();
            }
        return nullptr;
    }

    void write_outputs() {
        const PlantOutputs y = plant_outputs(*model_, x_);
        out_[slots_[0]] = y.q;
        out_[slots_[1]] = y.q_dot;
        out_[slots_[2]] = y.theta;
        out_[slots_[3]] = y.theta_dot;
        out_[slots_[4]] = y.elastic_torque;
        XP d;
        plant_derivative(*model_, x_, input(time), d);
        for (int i = 0; i < 4; ++i) xdot_[i] = d[i];
    }

    Scenario sc_;
    std::optional<FlexibleJoint1> model_;
    DisturbanceParameters disturbance_;
    Limits limits_;
    std::vector<const StopRule*> rules_;
    std::string reason_;
    std::array<double, 5> out_{};
    std::array<std::size_t, 5> slots_{};
    std::array<double, 4> xdot_{};
    int state_vr_[4]{-1, -1, -1, -1};
    double u_{0.0}, d_link_{0.0}, d_motor_{0.0};
    XP x_{XP::Zero()}, next_;
    Rk4Data<XP> w_;
    double dt_{0.0}, t0_{0.0};
    long long k_{0};
    bool stopped_{false};
};

}  // namespace flexarm::fmu
