// flexarm_closed_loop: the whole benchmark loop (plant, sensing, controller, actuator) under
// continuous control, stepped exactly as flexarm::simulate_continuous steps it: RK4 at sim.dt on
// [q, q', theta, theta', J_hat, b_hat] with the controller in every stage, then the clamp of the
// estimates and the stop rules. A communication step is a whole number of such steps, and the
// outputs at a communication point t_k are the trace's row k.
#pragma once

#include <deque>
#include <optional>

#include "table.hpp"

namespace flexarm::fmu {

/// A scenario with every optional signal of the loop switched on, so that the output list (and
/// the XML) does not depend on parameter values. The run itself uses the scenario as set.
inline Scenario all_signals_scenario() {
    Scenario sc;
    sc.actuator.max_torque = 1.0;
    sc.sensing.link_counts = 1;
    sc.disturbance.link.constant = 1.0;
    return sc;
}

class ClosedLoopUnit : public Unit {
public:
    using X = LoopModel::State;

    ClosedLoopUnit() : full_(all_signals_scenario()), S_(full_), sig_(S_.layout.size(), 0.0) {
        add_time();
        const auto& names = S_.layout.names();
        const auto& units = S_.layout.units();
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] != "t") add_signal(Causality::output, names[i], units[i], signal_doc(names[i]), &sig_[i]);
        ParameterBuilder b(vars, sc_);
        b.add_table([](const Field& f) { return key_of(f) != "sim.t_final"; },
                    [&](const Field& f, std::optional<double>& field) {
                        const std::string key = key_of(f);
                        nominal_.push_back(plant_value(sc_, f.key));
                        from_plant_.push_back(true);
                        b.add_real(key, f.unit, std::string(f.doc) + " Used when " + key + "_from_plant is false.", &nominal_.back());
                        b.add_boolean(key + "_from_plant", std::string("true: ") + key + " is the plant's value (the table's \"plant\").",
                                      &from_plant_.back());
                        or_plant_.push_back({&field, &nominal_.back(), &from_plant_.back()});
                    });
    }

    const char* model_name() const override { return "flexarm_closed_loop"; }
    const char* description() const override {
        return "flexarm: the one-joint elastic-joint plant under the two-loop adaptive controller, continuous control (spec/SEMANTICS.md)";
    }

    void initialize(double t0) override {
        for (const auto& o : or_plant_) *o.field = *o.from_plant ? std::nullopt : std::optional<double>(*o.value);
        Scenario run = sc_;
        if (run.controller.sample_period != 0.0)
            throw ValidationError("controller.sample_period",
                                  "this FMU runs continuous control (0); for sampled control connect flexarm_controller to flexarm_plant (got " +
                                      number_text(run.controller.sample_period) + ")");
        run.sim.t_final = run.sim.dt;  // the host sets the horizon; one step keeps the grid rules checkable
        run.validate();
        require_kind("plant.kind", run.plant.kind, "flexible_joint_1");
        require_kind("controller.kind", run.controller.kind, "two_loop_adaptive");
        require_servo(run.controller.inner_loop);
        trim_reference(run.reference);
        L_.emplace(run);
        rules_ = active_stop_rules(L_->limits);
        t0_ = t0;
        k_ = 0;
        x_ = L_->initial;
        r0_ = reference(L_->reference, t0_);
        t_end_ = std::nan("");
        time = t0_;
        stopped_ = false;
        write_outputs();
        initialized = true;
    }

    void do_step(double t, double h) override {
        const double dt = L_->dt;
        if (stopped_) throw StepError("the run has stopped; no further steps");
        if (std::fabs(t - now()) > 1e-6 * dt)
            throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(now()) + " s");
        const StepPlan plan = plan_step(h, dt, "sim.dt");
        for (long long i = 0; i < plan.whole; ++i) step(dt, false, 0.0);
        if (plan.rest > 0.0) step(t + h - now(), true, t + h);
        time = now();
        write_outputs();
    }

    void save(StateWriter& w) const override {
        for (int i = 0; i < X::RowsAtCompileTime; ++i) w.put(x_[i]);
        for (const ReferenceSample* r : {&r0_, &r1_}) w.put(*r);
        w.put(t0_);
        w.put(t_end_);
        w.put(k_);
        w.put(time);
        w.put(stopped_);
    }
    void load(StateReader& r) override {
        for (int i = 0; i < X::RowsAtCompileTime; ++i) r.get(x_[i]);
        for (ReferenceSample* s : {&r0_, &r1_}) r.get(*s);
        r.get(t0_);
        r.get(t_end_);
        r.get(k_);
        r.get(time);
        r.get(stopped_);
        write_outputs();
    }

private:
    struct OrPlant {
        std::optional<double>* field;
        double* value;
        bool* from_plant;
    };

    double now() const { return t0_ + static_cast<double>(k_) * L_->dt; }

    /// One RK4 step of length dt from now(); a step off the grid (`off_grid`) ends at `end` and
    /// starts the grid there.
    void step(double dt, bool off_grid, double end) {
        const LoopModel& L = *L_;
        const double t = now();
        r0_ = (t_end_ == t) ? r1_ : reference(L.reference, t);  // reuse only when bit-identical
        rh_ = reference(L.reference, t + 0.5 * dt);
        r1_ = reference(L.reference, t + dt);
        auto f = [&](int stage, double ts, const X& xs, X& xdot) {
            const ReferenceSample& r = stage == 0 ? r0_ : (stage == 3 ? r1_ : rh_);
            loop_derivative(L, S_, ts, r, xs, xdot);
        };
        rk4_step(f, t, x_, dt, w_, next_);
        auto a_hat = next_.template tail<2>();
        clamp_into(L.controller.box, a_hat);
        t_end_ = t + dt;
        const char* reason = nullptr;
        if (const char* status = detail::check_stop(rules_, L.limits, L, next_, next_.template head<4>(), &reason)) {
            stopped_ = true;
            time = t;
            write_outputs();
            throw Stopped(std::string(status) + ": " + reason + " at t = " + number_text(t + dt) + " s", t);
        }
        x_ = next_;
        if (off_grid) {
            t0_ = end;
            k_ = 0;
        } else {
            ++k_;
        }
    }

    /// The signals at (t_k, x_k): the trace's row k.
    void write_outputs() {
        const LoopModel& L = *L_;
        const double t = now();
        const ReferenceSample r = reference(L.reference, t);
        sig_[S_.t] = t;
        sig_[S_.q_ref] = r.q;
        sig_[S_.error] = x_[0] - r.q;
        S_.plant.write(plant_outputs(L.plant, x_.template head<4>()), sig_.data());
        X xd;
        loop_derivative(L, S_, t, r, x_, xd, sig_.data());
    }

    Scenario sc_;
    std::deque<double> nominal_;
    std::deque<bool> from_plant_;
    std::vector<OrPlant> or_plant_;
    LoopModel full_;
    LoopSignals S_;
    std::vector<double> sig_;
    std::optional<LoopModel> L_;
    std::vector<const StopRule*> rules_;
    Rk4Data<X> w_;
    X x_, next_;
    ReferenceSample r0_, rh_, r1_;
    double t0_{0.0}, t_end_{0.0};
    long long k_{0};
    bool stopped_{false};
};

}  // namespace flexarm::fmu
