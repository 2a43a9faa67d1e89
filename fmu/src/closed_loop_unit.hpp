// flexarm_closed_loop: the whole benchmark loop (plant, sensing, controller, actuator), stepped by
// the core's runner (flexarm/sim/runner.hpp: HostContinuous, HostSampled) on the core's own loops:
//   controller.sample_period = 0: continuous control, JointContinuousLoop (the golden semantics);
//   controller.sample_period > 0: sampled control, JointSampledLoop (measure, law, delay, saturation,
//                                 the command held while the plant integrates), as simulate_sampled.
// The grid is t_k = t_start + k sim.dt; with t_start = 0 the outputs at a grid point t_k are the core
// trace's row k, bit for bit. A communication point between two grid points splits that grid step.
#pragma once

#include <algorithm>
#include <deque>
#include <limits>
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
        return "flexarm: the one-joint elastic-joint plant under the two-loop adaptive controller, continuous or sampled control (spec/SEMANTICS.md)";
    }

    void initialize(double t0) override {
        for (const auto& o : or_plant_) *o.field = *o.from_plant ? std::nullopt : std::optional<double>(*o.value);
        Scenario run = sc_;
        run.sim.t_final = std::max(run.sim.dt, run.controller.sample_period);  // the host sets the horizon
        run.validate();
        require_kind("plant.kind", run.plant.kind, "flexible_joint_1");
        require_kind("controller.kind", run.controller.kind, "two_loop_adaptive");
        require_servo(run.controller.inner_loop);
        trim_reference(run.reference);
        chost_.reset();
        cloop_.reset();
        shost_.reset();
        sloop_.reset();
        L_.emplace(run);
        L_->steps = std::numeric_limits<long long>::max();  // no horizon of the core's own: the host's
        if (L_->sampled()) {
            sloop_.emplace(*L_, S_);
            shost_.emplace(*sloop_, t0);
        } else {
            cloop_.emplace(*L_, S_);
            chost_.emplace(*cloop_, t0);
        }
        time = t0;
        stopped_ = false;
        copy_outputs();
        initialized = true;
    }

    void do_step(double t, double h) override {
        const double dt = L_->dt;
        if (stopped_) throw StepError("the run has stopped; no further steps");
        if (std::fabs(t - time) > 1e-6 * dt)
            throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(time) + " s");
        check_step(h, dt, "sim.dt");  // refuses a step that is not positive or too long, before any work
        const char* reason = nullptr;
        const char* status = shost_ ? shost_->advance(h, &reason) : chost_->advance(h, &reason);
        time = shost_ ? shost_->time() : chost_->time();
        copy_outputs();
        if (status) {
            stopped_ = true;
            const double at = shost_ ? shost_->stop_time() : chost_->stop_time();
            throw Stopped(std::string(status) + ": " + reason + " at t = " + number_text(at) + " s", time);
        }
    }

    void save(StateWriter& w) const override {
        w.put(stopped_);
        w.put(time);
        if (chost_) {
            w.put(chost_->grid_index());
            w.put(chost_->offset());
            for (int i = 0; i < ContinuousHost::X::RowsAtCompileTime; ++i) w.put(chost_->state()[i]);
            return;
        }
        w.put(shost_->grid_index());
        w.put(shost_->offset());
        for (int i = 0; i < 4; ++i) w.put(shost_->state()[i]);
        for (double v : sig_) w.put(v);
        const JointSampledLoop& l = *sloop_;
        put_sensor(w, l.sensor_data);
        for (double v : l.queue) w.put(v);
        w.put(static_cast<std::uint64_t>(l.head));
        w.put(l.applied);
        w.put(l.meas);
        w.put(l.ref);
        w.put(l.a_hat[0]);
        w.put(l.a_hat[1]);
    }
    void load(StateReader& r) override {
        r.get(stopped_);
        r.get(time);
        long long k = 0;
        double s = 0.0;
        r.get(k);
        r.get(s);
        if (chost_) {
            ContinuousHost::X x;
            for (int i = 0; i < x.size(); ++i) r.get(x[i]);
            chost_->restore(k, s, x);
            copy_outputs();
            return;
        }
        FlexibleJoint1::State x;
        for (int i = 0; i < 4; ++i) r.get(x[i]);
        std::vector<double> sig(sig_.size());
        for (double& v : sig) r.get(v);
        shost_->restore(k, s, x, sig.data());
        JointSampledLoop& l = *sloop_;
        get_sensor(r, l.sensor_data);
        for (double& v : l.queue) r.get(v);
        std::uint64_t head = 0;
        r.get(head);
        l.head = static_cast<std::size_t>(head) % l.queue.size();
        r.get(l.applied);
        r.get(l.meas);
        r.get(l.ref);
        r.get(l.a_hat[0]);
        r.get(l.a_hat[1]);
        copy_outputs();
    }

private:
    using ContinuousLoop = JointContinuousLoop<TwoLoopLaw>;
    using ContinuousHost = HostContinuous<ContinuousLoop>;
    using SampledHost = HostSampled<JointSampledLoop>;

    struct OrPlant {
        std::optional<double>* field;
        double* value;
        bool* from_plant;
    };

    /// The outputs: the runner's signals at the FMU's time.
    void copy_outputs() {
        const double* sig = shost_ ? shost_->signals() : chost_->signals();
        std::copy(sig, sig + sig_.size(), sig_.begin());
    }

    Scenario sc_;
    std::deque<double> nominal_;
    std::deque<bool> from_plant_;
    std::vector<OrPlant> or_plant_;
    LoopModel full_;
    LoopSignals S_;
    std::vector<double> sig_;
    std::optional<LoopModel> L_;
    std::optional<ContinuousLoop> cloop_;
    std::optional<ContinuousHost> chost_;
    std::optional<JointSampledLoop> sloop_;
    std::optional<SampledHost> shost_;
    bool stopped_{false};
};

}  // namespace flexarm::fmu
