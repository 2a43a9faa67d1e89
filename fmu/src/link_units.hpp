// flexarm_link_closed_loop and flexarm_link_plant: the flexible link (plant.kind = flexible_link,
// flexarm/sim/flexible_link_loop.hpp), stepped by the core's runner (flexarm/sim/runner.hpp).
//   closed loop  the link under the adaptive outer loop (and the motor servo with an elastic drive),
//                the shaper, notch, prefilter, strain feedback and payload estimate of [link]:
//                controller.sample_period = 0 continuous (LinkContinuousLoop), > 0 sampled
//                (LinkSampledLoop), as simulate() runs them.
//   plant        the link alone (LinkPlantLoop) under the input applied_torque, held over a step
//                (the hub's torque with a rigid drive, the motor's with an elastic one), plus the
//                inputs d_link, d_motor on the disturbance.* torques.
// The outputs are the core's trace columns of every option, eta_i and eta_dot_i for up to 30 modes;
// a column the run does not have (an option off, a mode above plant.modes) reads 0.
#pragma once

#include <algorithm>
#include <deque>
#include <limits>
#include <map>
#include <optional>

#include "table.hpp"

namespace flexarm::fmu {

constexpr int kMaxLinkModes = 30;  ///< plant.modes' upper limit (validate_link_modes)

/// A link scenario with every optional column of the trace switched on (the output list may not
/// depend on parameter values); the run uses the scenario as set.
inline Scenario all_link_signals_scenario() {
    Scenario sc;
    sc.plant.kind = "flexible_link";
    sc.plant.drive = "elastic";
    sc.plant.modes = kMaxLinkModes;
    sc.plant.beam_thickness = 0.01;
    sc.link.design_modes = 1;
    sc.link.shaper = "zv";
    sc.link.notch = "command";
    sc.link.prefilter_order = 1;
    sc.link.prefilter_cutoff = 10.0;
    sc.link.payload = "estimate";
    sc.link.strain_gain = 0.5;
    sc.actuator.max_torque = 1.0;
    sc.sensing.link_counts = 1;
    sc.disturbance.link.constant = 1.0;
    return sc;
}

/// What a column of the link's trace is, where it differs from the one joint's or is the link's own.
inline std::string link_signal_doc(const std::string& name) {
    static const std::pair<const char*, const char*> docs[] = {
        {"q", "Hub angle q."},
        {"q_dot", "Hub velocity q'."},
        {"theta", "Motor angle theta (= q with plant.drive = rigid)."},
        {"theta_dot", "Motor velocity theta' (= q' with plant.drive = rigid)."},
        {"elastic_torque", "plant.drive = rigid: the root moment EI w''(0); elastic: the joint's torque K (theta - q) + D (theta' - q')."},
        {"q_ref", "Desired hub angle q_d(t) (reference.*), before the shaper and the prefilter."},
        {"error", "Tracking error e = q - q_d (q the hub's true angle)."},
        {"desired_torque", "Outer loop's torque J_hat q_ddot_r + b_hat q_dot_r - k_s s (plus the strain feedback): the hub torque with a rigid drive."},
        {"motor_torque", "Torque commanded (before the notch, the delay and the saturation): the hub's with a rigid drive, the motor servo's with an elastic one."},
        {"applied_torque", "Torque acting on the hub (rigid drive) or the motor (elastic drive): the command after the notch, the delay and the saturation."},
        {"q_measured", "Angle the controller reads (link.measurement: the hub, or the tip from the hub, q + w(L)/L; sensing.*)."},
        {"q_dot_measured", "Its rate as the controller reads it (sensing.velocity)."},
        {"d_hub", "Disturbance torque on the hub (disturbance.link_*, and disturbance.motor_* too with a rigid drive)."},
        {"d_motor", "Disturbance torque on the motor, disturbance.motor_* (elastic drive)."},
        {"root_moment", "Bending moment at the link's root, EI w''(0) (elastic drive; with a rigid one it is elastic_torque)."},
        {"q_command", "Reference the controller tracks: q_d after the shaper and the prefilter (link.shaper, link.prefilter_*)."},
        {"omitted_energy", "Energy of the modes above link.design_modes (the modes the design model omits)."},
        {"tip_mass_hat", "Estimate of the tip mass m_hat (link.payload = estimate): J_hat = J_0 + L^2 m_hat."},
        {"strain_feedback", "Strain feedback torque k_eps EI w''(0) added to the hub torque (link.strain_gain)."},
        {"tip_position", "Arc position of the tip, L q + w(L)."},
        {"tip_deflection", "Tip deflection w(L) from the hub's line."},
        {"root_curvature", "Curvature of the link at its root, w''(0)."},
        {"root_strain", "Surface strain at the root, (plant.beam_thickness / 2) w''(0) (0 when beam_thickness is 0)."},
    };
    for (const auto& [n, d] : docs)
        if (name == n) return d;
    auto mode = [&](const char* prefix) -> std::string {
        return name.rfind(prefix, 0) == 0 ? name.substr(std::string(prefix).size()) : std::string();
    };
    if (const std::string i = mode("eta_dot_"); !i.empty())
        return "Rate of modal coordinate " + i + " (m.kg^0.5/s, mass-normalised; 0 when plant.modes < " + i + ").";
    if (const std::string i = mode("eta_"); !i.empty())
        return "Modal coordinate " + i + " of the link's clamped assumed modes (m.kg^0.5, mass-normalised; 0 when plant.modes < " + i + ").";
    return signal_doc(name);
}

/// The FMI unit of a trace column: the core's, except the modal coordinates' m·kg^0.5, which
/// Modelica's unit syntax (integer exponents) cannot write: those carry their unit in the description.
inline std::string link_signal_unit(const std::string& name, const std::string& unit) {
    return name.rfind("eta_", 0) == 0 ? std::string() : unit;
}

/// The output list of a link FMU and the copy of a run's signals into it, by column name.
class LinkOutputs {
public:
    /// Adds every column of `full` but `skip` as an output of `vars`.
    void add(std::vector<Variable>& vars, const SignalLayout& full, const std::vector<std::string>& skip) {
        names_.clear();
        for (std::size_t i = 0; i < full.size(); ++i)
            if (std::find(skip.begin(), skip.end(), full.names()[i]) == skip.end()) names_.push_back(i);
        values_.assign(names_.size(), 0.0);
        for (std::size_t j = 0; j < names_.size(); ++j) {
            const std::string& n = full.names()[names_[j]];
            Variable v;
            v.name = n;
            v.type = Type::real;
            v.causality = Causality::output;
            v.unit = link_signal_unit(n, full.units()[names_[j]]);
            v.description = link_signal_doc(n);
            v.real = &values_[j];
            vars.push_back(std::move(v));
            index_[n] = j;
        }
    }
    /// The run's layout: which output each of its columns goes to (none: a column the FMU skips).
    void bind(const SignalLayout& run) {
        slot_.assign(run.size(), kNone);
        for (std::size_t i = 0; i < run.size(); ++i)
            if (auto it = index_.find(run.names()[i]); it != index_.end()) slot_[i] = it->second;
        std::fill(values_.begin(), values_.end(), 0.0);
    }
    void copy(const double* sig) {
        for (std::size_t i = 0; i < slot_.size(); ++i)
            if (slot_[i] != kNone) values_[slot_[i]] = sig[i];
    }
    const std::vector<double>& values() const { return values_; }
    std::vector<double>& values() { return values_; }

private:
    static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> names_;
    std::map<std::string, std::size_t> index_;
    std::vector<std::size_t> slot_;
    std::vector<double> values_;
};

/// Validates a link scenario as simulate() does (Scenario::validate, then the link's own rules).
inline void validate_link_run(const Scenario& run) {
    run.validate();
    validate_link_modes(run);
    validate_flexible_link(run);
}

/// The flexible link's closed loop.
class LinkClosedLoopUnit : public Unit {
public:
    LinkClosedLoopUnit() {
        add_time();
        sc_.plant.kind = "flexible_link";
        {
            const Scenario all = all_link_signals_scenario();
            const LinkLoop full(all);
            const LinkLoopSignals S(full);
            outputs_.add(vars, S.layout, {"t"});
        }
        ParameterBuilder b(vars, sc_, PlantKind::link);
        b.add_table([](const Field& f) { return key_of(f) != "sim.t_final"; },
                    [&](const Field& f, std::optional<double>& field) {
                        const std::string key = key_of(f);
                        nominal_.push_back(plant_value(sc_, f.key));
                        from_plant_.push_back(true);
                        b.add_real(key, f.unit, std::string(f.doc) + " Used when " + key + "_from_plant is false (plant.drive = elastic).",
                                   &nominal_.back());
                        b.add_boolean(key + "_from_plant", std::string("true: ") + key + " is the plant's value (the table's \"plant\").",
                                      &from_plant_.back());
                        or_plant_.push_back({&field, &nominal_.back(), &from_plant_.back()});
                    });
    }

    const char* model_name() const override { return "flexarm_link_closed_loop"; }
    const char* description() const override {
        return "flexarm: the flexible link (plant.kind = flexible_link) under the adaptive outer loop, continuous or sampled control (docs/flexible_link.md)";
    }

    void initialize(double t0) override {
        for (const auto& o : or_plant_) *o.field = *o.from_plant ? std::nullopt : std::optional<double>(*o.value);
        Scenario run = sc_;
        run.sim.t_final = std::max(run.sim.dt, run.controller.sample_period);  // the host sets the horizon
        trim_reference(run.reference);
        validate_link_run(run);
        require_kind("controller.kind", run.controller.kind, "two_loop_adaptive");
        require_servo(run.controller.inner_loop);
        chost_.reset();
        cloop_.reset();
        shost_.reset();
        sloop_.reset();
        S_.reset();
        L_.emplace(run);
        L_->steps = std::numeric_limits<long long>::max();  // no horizon of the core's own: the host's
        S_.emplace(*L_);
        outputs_.bind(S_->layout);
        if (L_->sampled()) {
            sloop_.emplace(*L_, *S_);
            shost_.emplace(*sloop_, t0);
        } else {
            cloop_.emplace(*L_, *S_);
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
            put_vector(w, chost_->state());
            return;
        }
        w.put(shost_->grid_index());
        w.put(shost_->offset());
        put_vector(w, shost_->state());
        const std::size_t n = S_->layout.size();
        for (std::size_t i = 0; i < n; ++i) w.put(shost_->signals()[i]);
        const LinkSampledLoop& l = *sloop_;
        put_sensor(w, l.sensor_data);
        for (double v : l.queue) w.put(v);
        w.put(static_cast<std::uint64_t>(l.head));
        w.put(l.a_hat[0]);
        w.put(l.a_hat[1]);
        w.put(l.meas);
        w.put(l.ref);  // recomputed at each sample before it is read; saved so a restored state is whole
        w.put(l.applied);
        w.put(l.held);
    }
    void load(StateReader& r) override {
        r.get(stopped_);
        r.get(time);
        long long k = 0;
        double s = 0.0;
        r.get(k);
        r.get(s);
        if (chost_) {
            chost_->restore(k, s, get_vector(r, chost_->state().size()));
            copy_outputs();
            return;
        }
        const Eigen::VectorXd x = get_vector(r, shost_->state().size());
        std::vector<double> sig(S_->layout.size());
        for (double& v : sig) r.get(v);
        shost_->restore(k, s, x, sig.data());
        LinkSampledLoop& l = *sloop_;
        get_sensor(r, l.sensor_data);
        for (double& v : l.queue) r.get(v);
        std::uint64_t head = 0;
        r.get(head);
        l.head = static_cast<std::size_t>(head) % l.queue.size();
        r.get(l.a_hat[0]);
        r.get(l.a_hat[1]);
        r.get(l.meas);
        r.get(l.ref);
        r.get(l.applied);
        r.get(l.held);
        copy_outputs();
    }

private:
    struct OrPlant {
        std::optional<double>* field;
        double* value;
        bool* from_plant;
    };
    void copy_outputs() { outputs_.copy(shost_ ? shost_->signals() : chost_->signals()); }

    Scenario sc_;
    std::deque<double> nominal_;
    std::deque<bool> from_plant_;
    std::vector<OrPlant> or_plant_;
    LinkOutputs outputs_;
    std::optional<LinkLoop> L_;
    std::optional<LinkLoopSignals> S_;
    std::optional<LinkContinuousLoop> cloop_;
    std::optional<HostContinuous<LinkContinuousLoop>> chost_;
    std::optional<LinkSampledLoop> sloop_;
    std::optional<HostSampled<LinkSampledLoop>> shost_;
    bool stopped_{false};
};

/// The flexible link alone.
class LinkPlantUnit : public Unit {
public:
    LinkPlantUnit() {
        add_time();
        sc_.plant.kind = "flexible_link";
        {
            const Scenario all = all_link_signals_scenario();
            const LinkLoop full(all);
            const LinkLoopSignals S(full);
            // The plant's columns: not the controller's, nor those of options of the closed loop.
            static const char* const controller_columns[] = {"t", "q_ref", "error", "J_hat", "b_hat", "filtered_error", "desired_torque",
                                                             "motor_torque", "theta_d", "applied_torque", "saturated", "q_measured",
                                                             "q_dot_measured", "theta_measured", "theta_dot_measured", "q_command",
                                                             "omitted_energy", "tip_mass_hat", "strain_feedback",
                                                             "d_hub", "d_motor"};  // the disturbances: parameters and inputs here
            outputs_.add(vars, S.layout, std::vector<std::string>(std::begin(controller_columns), std::end(controller_columns)));
        }
        add_signal(Causality::input, "applied_torque", "N·m",
                   "Drive torque (held over a communication step): on the hub with plant.drive = rigid, on the motor with elastic.", &u_, true);
        add_signal(Causality::input, "d_link", "N·m", "Disturbance torque on the hub, added to the disturbance.link_* torque.", &d_link_, true);
        add_signal(Causality::input, "d_motor", "N·m",
                   "Disturbance torque on the motor (on the hub with a rigid drive), added to the disturbance.motor_* torque.", &d_motor_, true);
        ParameterBuilder b(vars, sc_, PlantKind::link);
        b.add_table(
            [](const Field& f) {
                const std::string s = f.section, k = key_of(f);
                return s == "plant" || s == "disturbance" || s == "limits" || k == "initial.state" || k == "sim.dt";
            },
            [](const Field&, std::optional<double>&) {});
    }

    const char* model_name() const override { return "flexarm_link_plant"; }
    const char* description() const override {
        return "flexarm: the flexible link (plant.kind = flexible_link): a slender Euler-Bernoulli link on a hub, rigid or elastic drive";
    }

    void initialize(double t0) override {
        Scenario run = sc_;
        run.sim.t_final = run.sim.dt;  // the host sets the horizon
        validate_link_run(run);
        host_.reset();
        loop_.reset();
        S_.reset();
        L_.emplace(run);
        L_->steps = std::numeric_limits<long long>::max();
        S_.emplace(*L_);
        outputs_.bind(S_->layout);
        loop_.emplace(*L_, *S_);
        set_inputs();
        host_.emplace(*loop_, t0);
        time = t0;
        stopped_ = false;
        outputs_.copy(host_->signals());
        initialized = true;
    }

    /// After an input change: the disturbance columns (d_hub, d_motor) take the new inputs now.
    void update_outputs() override {
        if (!initialized) return;
        set_inputs();
        std::vector<double> sig(host_->signals(), host_->signals() + S_->layout.size());
        loop_->write_sample(host_->time(), host_->state(), sig.data());
        host_->restore(host_->grid_index(), host_->offset(), host_->state(), sig.data());
        outputs_.copy(host_->signals());
    }

    void do_step(double t, double h) override {
        const double dt = L_->dt;
        if (stopped_) throw StepError("the run has stopped; no further steps");
        if (std::fabs(t - time) > 1e-6 * dt)
            throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(time) + " s");
        check_step(h, dt, "sim.dt");
        set_inputs();
        const char* reason = nullptr;
        const char* status = host_->advance(h, &reason);
        time = host_->time();
        outputs_.copy(host_->signals());
        if (status) {
            stopped_ = true;
            throw Stopped(std::string(status) + ": " + reason + " at t = " + number_text(host_->stop_time()) + " s", time);
        }
    }

    void save(StateWriter& w) const override {
        w.put(stopped_);
        w.put(time);
        w.put(host_->grid_index());
        w.put(host_->offset());
        put_vector(w, host_->state());
    }
    void load(StateReader& r) override {
        r.get(stopped_);
        r.get(time);
        long long k = 0;
        double s = 0.0;
        r.get(k);
        r.get(s);
        const Eigen::VectorXd x = get_vector(r, host_->state().size());
        set_inputs();
        std::vector<double> sig(S_->layout.size(), 0.0);
        loop_->write_sample(host_->grid_time(k) + s, x, sig.data());
        host_->restore(k, s, x, sig.data());
        outputs_.copy(host_->signals());
    }

private:
    void set_inputs() {
        loop_->torque = u_;
        loop_->d_link = d_link_;
        loop_->d_motor = d_motor_;
    }

    Scenario sc_;
    LinkOutputs outputs_;
    double u_{0.0}, d_link_{0.0}, d_motor_{0.0};
    std::optional<LinkLoop> L_;
    std::optional<LinkLoopSignals> S_;
    std::optional<LinkPlantLoop> loop_;
    std::optional<HostSampled<LinkPlantLoop>> host_;
    bool stopped_{false};
};

}  // namespace flexarm::fmu
