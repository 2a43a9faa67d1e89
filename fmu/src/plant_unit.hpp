// flexarm_plant: the one-joint elastic-joint plant alone (plant/flexible_joint_1.hpp).
//   inputs   applied_torque u [N·m] (held over a communication step), d_link, d_motor [N·m]
//            (added to the disturbance.* torques of the parameters)
//   outputs  q, q_dot, theta, theta_dot, elastic_torque (the plant's signal registry)
// Co-simulation: the core's runner (HostSampled) on JointPlantLoop: classical RK4 at sim.dt with the
// inputs held, as the core's sampled loop integrates the plant between controller samples, then the
// stop rules of limits.*; a communication point between grid points splits that grid step.
// Model exchange: the states [q, q_dot, theta, theta_dot] and plant_derivative().
#pragma once

#include <array>
#include <limits>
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
        run.sim.t_final = run.sim.dt;  // the host sets the horizon
        run.validate();
        require_kind("plant.kind", run.plant.kind, "flexible_joint_1");
        host_.reset();
        loop_.reset();
        S_.reset();
        L_.emplace(run);
        L_->steps = std::numeric_limits<long long>::max();  // no horizon of the core's own: the host's
        S_.emplace(*L_);
        loop_.emplace(*L_, *S_);
        set_inputs();
        host_.emplace(*loop_, t0);
        x_ = host_->state();
        time = t0;
        stopped_ = false;
        write_outputs();
        initialized = true;
    }

    /// Co-simulation: the core's runner (HostSampled) steps the plant under the held inputs.
    void do_step(double t, double h) override {
        const double dt = L_->dt;
        if (stopped_) throw StepError("the run has stopped; no further steps");
        if (std::fabs(t - host_->time()) > 1e-6 * dt)
            throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(host_->time()) + " s");
        check_step(h, dt, "sim.dt");  // refuses a step that is not positive or too long, before any work
        set_inputs();
        const char* reason = nullptr;
        const char* status = host_->advance(h, &reason);
        x_ = host_->state();
        time = host_->time();
        write_outputs();
        if (status) {
            stopped_ = true;
            throw Stopped(std::string(status) + ": " + reason + " at t = " + number_text(host_->stop_time()) + " s", time);
        }
    }

    void update_outputs() override {
        if (loop_) write_outputs();
    }

    void save(StateWriter& w) const override {
        for (int i = 0; i < 4; ++i) w.put(x_[i]);
        w.put(host_->grid_index());
        w.put(host_->offset());
        w.put(time);
        w.put(stopped_);
    }
    void load(StateReader& r) override {
        for (int i = 0; i < 4; ++i) r.get(x_[i]);
        long long k = 0;
        double s = 0.0;
        r.get(k);
        r.get(s);
        r.get(time);
        r.get(stopped_);
        std::vector<double> sig(S_->layout.size(), 0.0);
        loop_->write_sample(host_->grid_time(k) + s, x_, sig.data());
        host_->restore(k, s, x_, sig.data());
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
        if (loop_) write_outputs();
    }
    void get_derivatives(double* xd) override {
        if (!loop_) throw StepError("derivatives are available after initialization");
        write_outputs();
        for (int i = 0; i < 4; ++i) xd[i] = xdot_[i];
    }
    bool next_time_event(double t, double& next) const override {
        // The disturbance steps switch on at their step times: a host's solver should stop there.
        bool any = false;
        if (!L_) return false;
        for (const DisturbanceSide* d : {&L_->disturbance.link, &L_->disturbance.motor})
            if (d->step != 0.0 && d->step_time > t && (!any || d->step_time < next)) {
                next = d->step_time;
                any = true;
            }
        return any;
    }

private:
    void set_inputs() {
        loop_->torque = u_;
        loop_->d_link = d_link_;
        loop_->d_motor = d_motor_;
    }

    /// The outputs and derivatives at (time, x_) under the inputs set (model exchange: the state set).
    void write_outputs() {
        set_inputs();
        const PlantOutputs y = plant_outputs(L_->plant, x_);
        out_[slots_[0]] = y.q;
        out_[slots_[1]] = y.q_dot;
        out_[slots_[2]] = y.theta;
        out_[slots_[3]] = y.theta_dot;
        out_[slots_[4]] = y.elastic_torque;
        XP d;
        loop_->plant_derivative(0, time, x_, d);
        for (int i = 0; i < 4; ++i) xdot_[i] = d[i];
    }

    Scenario sc_;
    std::array<double, 5> out_{};
    std::array<std::size_t, 5> slots_{};
    std::array<double, 4> xdot_{};
    int state_vr_[4]{-1, -1, -1, -1};
    double u_{0.0}, d_link_{0.0}, d_motor_{0.0};
    XP x_{XP::Zero()};  ///< the state: the runner's after each step (co-simulation), the importer's (model exchange)
    std::optional<LoopModel> L_;
    std::optional<LoopSignals> S_;
    std::optional<JointPlantLoop> loop_;
    std::optional<HostSampled<JointPlantLoop>> host_;
    bool stopped_{false};
};

}  // namespace flexarm::fmu
