// flexarm_controller: the two-loop adaptive controller alone, as a sampled controller with its
// sensing and actuator, exactly as flexarm::simulate_sampled runs it at each controller sample:
//   inputs   q, q_dot, theta, theta_dot: the plant's true state (sensing.* turns it into the
//            measurement: quantization, noise, filtered differences); q_ref, q_ref_dot, q_ref_ddot
//   outputs  motor_torque u (commanded), applied_torque (u delayed by delay_samples, saturated:
//            the plant's input), desired_torque tau_s_d, theta_d, J_hat, b_hat (the estimates in
//            use at this sample), filtered_error s, error e, saturated
// The outputs follow the inputs at the same communication point (direct feedthrough); fmi2DoStep
// then advances the estimates, Proj(a_hat + T a_hat'), unless frozen by saturation. The sample
// period T is controller.sample_period; 0 takes T = each communication step.
#pragma once

#include <array>
#include <deque>
#include <optional>
#include <sstream>

#include "table.hpp"

namespace flexarm::fmu {

class ControllerUnit : public Unit {
public:
    ControllerUnit() {
        add_time();
        SignalLayout layout;
        slots_.emplace(layout);
        theta_d_slot_ = layout.add("theta_d", "rad");
        error_slot_ = layout.add("error", "rad");
        applied_slot_ = layout.add("applied_torque", "N·m");
        saturated_slot_ = layout.add("saturated", "1");
        out_.assign(layout.size(), 0.0);
        for (std::size_t i = 0; i < layout.size(); ++i)
            add_signal(Causality::output, layout.names()[i], layout.units()[i], signal_doc(layout.names()[i]), &out_[i]);
        static const char* in_names[] = {"q", "q_dot", "theta", "theta_dot", "q_ref", "q_ref_dot", "q_ref_ddot"};
        static const char* in_units[] = {"rad", "rad/s", "rad", "rad/s", "rad", "rad/s", "rad/s²"};
        static const char* in_docs[] = {"Link angle (true; sensing.* applies).",  "Link velocity (true; sensing.* applies).",
                                        "Motor angle (true; sensing.* applies).", "Motor velocity (true; sensing.* applies).",
                                        "Desired link angle q_d.",                "q_d'.",
                                        "q_d''."};
        for (int i = 0; i < 7; ++i) add_signal(Causality::input, in_names[i], in_units[i], in_docs[i], &in_[i], true);
        ParameterBuilder b(vars, sc_);
        b.add_table(
            [](const Field& f) {
                const std::string s = f.section, k = key_of(f);
                return s == "controller" || s == "adaptation" || s == "actuator" || s == "sensing" || k == "initial.J_hat" ||
                       k == "initial.b_hat";
            },
            [&](const Field& f, std::optional<double>& field) {
                nominal_.push_back(plant_value(sc_, f.key));
                b.add_real(key_of(f), f.unit, std::string(f.doc) + " Here: the controller's value (start: the plant's default).",
                           &nominal_.back());
                or_plant_.push_back({&field, &nominal_.back()});
            });
    }

    const char* model_name() const override { return "flexarm_controller"; }
    const char* description() const override {
        return "flexarm: the two-loop adaptive controller (lesson section 5) as a sampled controller with sensing and actuator";
    }
    bool feedthrough() const override { return true; }

    void initialize(double t0) override {
        for (const auto& o : or_plant_) *o.field = *o.value;
        Scenario run = sc_;
        const double T = run.controller.sample_period;
        if (T > 0.0) {
            // Only the controller's keys matter here: choose a plant step that T is a multiple of
            // and that the (default) plant's elastic-mode rule accepts.
            const double m = std::ceil(T / max_step(run.plant));
            run.sim.dt = T / m;
            run.sim.t_final = T;
        }
        run.validate();
        require_kind("controller.kind", run.controller.kind, "two_loop_adaptive");
        require_servo(run.controller.inner_loop);
        controller_.emplace(run.controller, run.adaptation, run.plant);
        actuator_.emplace(run.actuator);
        sensor_.emplace(run.sensing);
        committed_.emplace(*sensor_);
        working_.emplace(*sensor_);
        T_ = T;
        queue_.assign(static_cast<std::size_t>(run.controller.delay_samples + 1), 0.0);
        head_ = 0;
        a_hat_ << run.initial.J_hat, run.initial.b_hat;
        t0_ = t0;
        j_ = 0;
        between_ = false;
        time = t0;
        initialized = true;
        update_outputs();
    }

    /// The controller at the current sample from the current inputs (may run several times).
    /// Between two samples (sampled control) the outputs hold the last sample's values.
    void update_outputs() override {
        if (between_) return;
        *working_ = *committed_;
        const FlexibleJoint1::State x(in_[0], in_[1], in_[2], in_[3]);
        const Measurement m = measure_sampled(*sensor_, *working_, x, T_ > 0.0 ? T_ : 1.0);
        const ReferenceSample r{in_[4], in_[5], in_[6]};
        control(*controller_, r, m, a_hat_, c_);
        frozen_ = controller_->freeze_on_saturation && saturates(*actuator_, c_.motor_torque);
        queue_[head_] = c_.motor_torque;
        const double delayed = queue_[(head_ + 1) % queue_.size()];
        slots_->write(a_hat_, c_, out_.data());
        out_[theta_d_slot_] = c_.theta_d;
        out_[error_slot_] = c_.error;
        out_[applied_slot_] = apply_actuator(*actuator_, delayed);
        out_[saturated_slot_] = saturates(*actuator_, delayed) ? 1.0 : 0.0;
    }

    /// Sampled control (T > 0): the controller samples at t_j = t_start + j T. A communication step
    /// may end at the next sample instant or before it (a master's shorter step at an input event
    /// or at its stop time); between samples the outputs are held and nothing is sampled. A step
    /// past the next sample instant is refused. T = 0: every communication point is a sample.
    void do_step(double t, double h) override {
        if (!(h > 0.0) || !std::isfinite(h)) throw StepError("communication step must be a finite number > 0 (got " + number_text(h) + ")");
        if (T_ > 0.0) {
            if (std::fabs(t - time) > 1e-6 * T_)
                throw StepError("communication point " + number_text(t) + " s is not the FMU's time " + number_text(time) + " s");
            const double next = t0_ + static_cast<double>(j_ + 1) * T_;
            if (t + h > next + 1e-9 * T_)
                throw StepError("communication step from " + number_text(t) + " s to " + number_text(t + h) + " s passes the next controller sample at " +
                                number_text(next) + " s: a step must end at or before each sample (controller.sample_period = " + number_text(T_) + " s)");
            if (!between_) commit_sample(T_);
            if (std::fabs(t + h - next) <= 1e-9 * T_) {
                ++j_;
                between_ = false;
                time = next;
            } else {
                between_ = true;
                time = t + h;
            }
            return;
        }
        commit_sample(h);
        ++j_;
        time = t + h;
    }

    void save(StateWriter& w) const override {
        std::ostringstream rng, normal;
        rng << committed_->rng;
        normal << committed_->normal;
        w.put_text(rng.str());
        w.put_text(normal.str());
        w.put(committed_->started);
        for (double v : {committed_->q_prev, committed_->theta_prev, committed_->q_dot, committed_->theta_dot}) w.put(v);
        w.put(static_cast<std::uint64_t>(queue_.size()));
        for (double v : queue_) w.put(v);
        w.put(static_cast<std::uint64_t>(head_));
        w.put(a_hat_[0]);
        w.put(a_hat_[1]);
        w.put(t0_);
        w.put(j_);
        w.put(time);
        w.put(between_);
        for (double v : out_) w.put(v);
    }
    void load(StateReader& r) override {
        std::istringstream rng(r.get_text()), normal(r.get_text());
        rng >> committed_->rng;
        normal >> committed_->normal;
        if (!rng || !normal) throw std::runtime_error("FMU state: the sensor's noise generator does not read back");
        r.get(committed_->started);
        for (double* v : {&committed_->q_prev, &committed_->theta_prev, &committed_->q_dot, &committed_->theta_dot}) r.get(*v);
        std::uint64_t n = 0, head = 0;
        r.get(n);
        if (n != queue_.size()) throw std::runtime_error("FMU state: the delay line does not match controller.delay_samples");
        for (double& v : queue_) r.get(v);
        r.get(head);
        head_ = static_cast<std::size_t>(head) % queue_.size();
        r.get(a_hat_[0]);
        r.get(a_hat_[1]);
        r.get(t0_);
        r.get(j_);
        r.get(time);
        r.get(between_);
        for (double& v : out_) r.get(v);  // between samples: the held outputs
        update_outputs();
    }

private:
    struct OrPlant {
        std::optional<double>* field;
        double* value;
    };

    /// The sample just taken becomes the controller's state: estimates advanced over `period`
    /// (unless frozen by saturation), sensor filters and the delay line moved on.
    void commit_sample(double period) {
        if (!frozen_) sampled_update(*controller_, a_hat_, c_.rate, period);
        *committed_ = *working_;
        head_ = (head_ + 1) % queue_.size();
    }

    Scenario sc_;
    std::deque<double> nominal_;
    std::vector<OrPlant> or_plant_;
    std::optional<ControllerSignals> slots_;
    std::size_t theta_d_slot_{0}, error_slot_{0}, applied_slot_{0}, saturated_slot_{0};
    std::vector<double> out_;
    std::array<double, 7> in_{};
    std::optional<TwoLoopAdaptive> controller_;
    std::optional<Actuator> actuator_;
    std::optional<Sensor> sensor_;
    std::optional<SensorData> committed_, working_;
    std::vector<double> queue_;
    std::size_t head_{0};
    TwoLoopAdaptive::State a_hat_{TwoLoopAdaptive::State::Zero()};
    ControlOutput c_;
    bool frozen_{false};
    bool between_{false};  ///< sampled control: the FMU's time is between two samples
    double T_{0.0}, t0_{0.0};
    long long j_{0};
};

}  // namespace flexarm::fmu
