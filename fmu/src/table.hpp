// The parameters of a flexarm FMU. They come from the core's description table
// (flexarm/core/describe.hpp): one FMI parameter per number, integer or choice key, one per entry
// of a [min, max] pair, of initial.state and of the reference lists; the start value is the
// table's default and the unit the table's. Outputs come from the components' signal registries.
#pragma once

#include <cstdio>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <flexarm/flexarm.hpp>

#include "unit.hpp"

namespace flexarm::fmu {

/// Entries offered for each of reference.amplitudes, .frequencies and .phases: FMI has no
/// variable-length parameters. Unused entries keep amplitude 0 (they add exactly nothing).
constexpr std::size_t kMaxSines = 8;

/// What each output signal of the one-joint loop is (the core's signal registry has names and
/// units only). A signal missing here is a build-time error of write_description.
inline const char* signal_doc(const std::string& name) {
    static const std::pair<const char*, const char*> docs[] = {
        {"q", "Link angle q."},
        {"q_dot", "Link velocity q'."},
        {"theta", "Motor (rotor) angle theta."},
        {"theta_dot", "Motor velocity theta'."},
        {"elastic_torque", "Torque in the joint's spring and damper: K (theta - q) + D (theta' - q')."},
        {"q_ref", "Desired link angle q_d(t) (reference.*)."},
        {"error", "Tracking error e = q - q_d (q as measured)."},
        {"J_hat", "Estimate of the link inertia J_l (the adaptation's state)."},
        {"b_hat", "Estimate of the link damping b_l (the adaptation's state)."},
        {"filtered_error", "Filtered error s = q' - q_d' + lambda e."},
        {"desired_torque", "Desired elastic torque tau_s_d = J_hat q_ddot_r + b_hat q_dot_r - k_s s (outer loop)."},
        {"motor_torque", "Motor torque u commanded by the inner loop (before delay and saturation)."},
        {"theta_d", "Desired motor angle theta_d = q + tau_s_d / K (inner loop's set point)."},
        {"applied_torque", "Torque acting on the rotor: the commanded u, delayed by controller.delay_samples and saturated at actuator.max_torque."},
        {"saturated", "1 while the applied torque is limited by actuator.max_torque, else 0."},
        {"q_measured", "Link angle as the controller reads it (sensing.*: encoder counts, noise)."},
        {"q_dot_measured", "Link velocity as the controller reads it (sensing.velocity)."},
        {"theta_measured", "Motor angle as the controller reads it (sensing.*: encoder counts, noise)."},
        {"theta_dot_measured", "Motor velocity as the controller reads it (sensing.velocity)."},
        {"d_link", "Link-side disturbance torque of disturbance.link_* at this instant."},
        {"d_motor", "Motor-side disturbance torque of disturbance.motor_* at this instant."},
    };
    for (const auto& [n, d] : docs)
        if (name == n) return d;
    return "";
}

/// The plant kind an FMU runs; it decides which rows of the table are its parameters.
enum class PlantKind { joint, link };

/// The sections a loop reads: the one-joint loop's (plant.kind = flexible_joint_1), and for the
/// flexible link also [link]; other sections of the table (the n-joint arm, say) are not FMU parameters.
inline bool kind_section(const Field& f, PlantKind kind = PlantKind::joint) {
    static const char* const names[] = {"plant", "controller", "adaptation", "initial", "reference",
                                        "actuator", "disturbance", "sensing", "sim", "limits"};
    if (kind == PlantKind::link && std::string(f.section) == "link") return true;
    for (const char* n : names)
        if (std::string(f.section) == n) return true;
    return false;
}
inline bool one_joint_section(const Field& f) { return kind_section(f, PlantKind::joint); }

/// Refuses a kind this FMU does not run, naming the key (the table may list more kinds).
inline void require_kind(const std::string& key, const std::string& value, const char* supported) {
    if (value != supported)
        throw ValidationError(key, std::string("this FMU runs ") + supported + " only (got '" + value + "')");
}

/// Refuses the inner loop this FMU does not run (backstepping: simulate() only).
inline void require_servo(const std::string& inner_loop) {
    if (inner_loop == "backstepping")
        throw ValidationError("controller.inner_loop", "this FMU runs servo and servo_feedforward only (got 'backstepping')");
}

/// The dotted key of a table row.
inline std::string key_of(const Field& f) { return *f.section ? std::string(f.section) + "." + f.key : std::string(f.key); }

/// Whether a row is an FMU parameter of a loop of `kind`. Not: sim.record_every (an FMU records
/// nothing; the master samples it), sim.integrator, rtol, atol (an FMU steps at the master's
/// communication step), the stiffness estimate (adaptation.stiffness, gamma_K, stiffness_filter) and
/// the backstepping gains (controller.k_z1, k_z2, adaptation.gamma_rho, gamma_beta): both add states
/// that only simulate()'s continuous loop integrates; plant.kind and controller.kind (the FMUs run
/// one kind each: two_loop_adaptive), the keys other controller kinds add (control/registry.hpp).
/// The one joint: not the rows the table marks as the flexible link's ("flexible_link: ..."). The
/// flexible link: those rows, and not the one-joint plant's rigid link and friction (link_inertia,
/// link_damping, the Coulomb terms: FlexibleLink does not read them) nor link.cost_* (weights of the
/// run's summary index J_c; an FMU has no summary).
inline bool fmu_parameter(const Field& f, PlantKind kind = PlantKind::joint) {
    static const char* const skipped[] = {"sim.record_every", "sim.integrator", "sim.rtol", "sim.atol", "adaptation.stiffness", "adaptation.gamma_K",
                                          "adaptation.stiffness_filter", "controller.k_z1", "controller.k_z2",
                                          "adaptation.gamma_rho", "adaptation.gamma_beta", "plant.kind", "controller.kind"};
    static const char* const link_skipped[] = {"plant.link_inertia", "plant.link_damping", "plant.link_coulomb", "plant.motor_coulomb",
                                               "plant.coulomb_velocity", "link.cost_error", "link.cost_modal", "link.cost_modal_rate",
                                               "link.cost_effort"};
    const bool link_row = std::string(f.doc).rfind("flexible_link:", 0) == 0;
    if (link_row && kind != PlantKind::link) return false;
    const std::string key = key_of(f);
    for (const char* k : skipped)
        if (key == k) return false;
    if (kind == PlantKind::link)
        for (const char* k : link_skipped)
            if (key == k) return false;
    if (std::string(f.section) == "controller")
        for (const auto& other : controller_kinds())
            if (other.name != TwoLoopAdaptiveKind::name)
                for (const auto& row : other.keys)
                    if (std::string(row.field.key) == f.key) return false;
    return true;
}

/// Splits "rad, rad/s, rad, rad/s" into its entries.
inline std::vector<std::string> split_units(const std::string& u) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = u.find(", ", start);
        out.push_back(u.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 2;
    }
    return out;
}

/// Builds the parameter variables of the table rows `uses` selects, bound to the fields of `sc`.
/// `or_plant(field, key, value)` handles a Kind::number_or_plant row (each unit says what "plant"
/// means for it). `sc` must outlive the variables and must not move.
class ParameterBuilder {
public:
    using OrPlant = std::function<void(const Field&, std::optional<double>&)>;

    ParameterBuilder(std::vector<Variable>& vars, Scenario& sc, PlantKind kind = PlantKind::joint) : vars_(vars), sc_(sc), kind_(kind) {}

    template <typename Uses>
    void add_table(Uses&& uses, const OrPlant& or_plant) {
        describe(sc_, [&](const Field& f, auto&& field) {
            using T = std::decay_t<decltype(field)>;
            if (f.kind == Kind::text || !kind_section(f, kind_) || !fmu_parameter(f, kind_) || !uses(f)) return;
            const std::string key = key_of(f);
            if constexpr (std::is_same_v<T, double>) {
                add_real(key, f.unit, f.doc, &field);
            } else if constexpr (std::is_same_v<T, long long>) {
                Variable v = base(key, Type::integer, f.unit, f.doc);
                v.integer = &field;
                v.start = std::to_string(field);
                vars_.push_back(std::move(v));
            } else if constexpr (std::is_same_v<T, std::string>) {
                Variable v = base(key, Type::string, f.unit, std::string(f.doc) + " One of: " + detail::list_choices(f.choices) + ".");
                v.string = &field;
                v.start = field;
                vars_.push_back(std::move(v));
            } else if constexpr (std::is_same_v<T, Bounds<double>>) {
                add_real(key + "[1]", f.unit, std::string("min of ") + f.doc, &field.min);
                add_real(key + "[2]", f.unit, std::string("max of ") + f.doc, &field.max);
            } else if constexpr (std::is_same_v<T, std::vector<double>>) {
                field.resize(kMaxSines, 0.0);
                for (std::size_t i = 0; i < kMaxSines; ++i)
                    add_real(key + "[" + std::to_string(i + 1) + "]", f.unit, f.doc, &field[i]);
            } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
                const auto units = split_units(f.unit);
                static const char* names[] = {"q", "q_dot", "theta", "theta_dot"};
                for (std::size_t i = 0; i < 4; ++i)
                    add_real(key + "[" + std::to_string(i + 1) + "]", units.size() == 4 ? units[i] : f.unit,
                             std::string(names[i]) + " at t = 0.", &field[i]);
            } else if constexpr (std::is_same_v<T, std::optional<double>>) {
                or_plant(f, field);
            }
        });
    }

    Variable base(const std::string& name, Type type, const std::string& unit, const std::string& doc) const {
        Variable v;
        v.name = name;
        v.type = type;
        v.causality = Causality::parameter;
        v.unit = unit;
        v.description = doc;
        return v;
    }

    void add_real(const std::string& name, const std::string& unit, const std::string& doc, double* p) {
        Variable v = base(name, Type::real, unit, doc);
        v.real = p;
        v.start = number_text(*p);
        vars_.push_back(std::move(v));
    }

    void add_boolean(const std::string& name, const std::string& doc, bool* p) {
        Variable v = base(name, Type::boolean, "", doc);
        v.boolean = p;
        v.start = *p ? "true" : "false";
        vars_.push_back(std::move(v));
    }

private:
    std::vector<Variable>& vars_;
    Scenario& sc_;
    PlantKind kind_;
};

/// The value of plant.<key> in `sc` (the number "plant" stands for in a number_or_plant row).
inline double plant_value(Scenario& sc, const char* key) {
    double out = 0.0;
    describe(sc, [&](const Field& f, auto&& field) {
        using T = std::decay_t<decltype(field)>;
        if constexpr (std::is_same_v<T, double>)
            if (std::string(f.section) == "plant" && std::string(f.key) == key) out = field;
    });
    return out;
}

/// Reference lists as the core reads them: trailing entries of amplitude 0 dropped, phases
/// dropped when all are zero (the table's default, "all phases are zero").
inline void trim_reference(ReferenceParameters& r) {
    std::size_t n = r.amplitudes.size();
    while (n > 0 && r.amplitudes[n - 1] == 0.0) --n;
    r.amplitudes.resize(n);
    r.frequencies.resize(n);
    r.phases.resize(n);
    bool all_zero = true;
    for (double p : r.phases) all_zero = all_zero && p == 0.0;
    if (all_zero) r.phases.clear();
}

/// Pieces of a run's state in an FMU state (StateWriter): a state vector with its size, a sensor's
/// noise generator and filters.
template <typename X>
void put_vector(StateWriter& w, const X& x) {
    w.put(static_cast<std::uint64_t>(x.size()));
    for (Eigen::Index i = 0; i < x.size(); ++i) w.put(x[i]);
}
inline Eigen::VectorXd get_vector(StateReader& r, Eigen::Index expected) {
    std::uint64_t n = 0;
    r.get(n);
    if (static_cast<Eigen::Index>(n) != expected) throw std::runtime_error("FMU state: the state's size does not match plant.modes and the filters");
    Eigen::VectorXd x(expected);
    for (Eigen::Index i = 0; i < expected; ++i) r.get(x[i]);
    return x;
}
inline void put_sensor(StateWriter& w, const SensorData& d) {
    std::ostringstream rng, normal;
    rng << d.rng;
    normal << d.normal;
    w.put_text(rng.str());
    w.put_text(normal.str());
    w.put(d.started);
    for (double v : {d.q_prev, d.theta_prev, d.q_dot, d.theta_dot}) w.put(v);
}
inline void get_sensor(StateReader& r, SensorData& d) {
    std::istringstream rng(r.get_text()), normal(r.get_text());
    rng >> d.rng;
    normal >> d.normal;
    if (!rng || !normal) throw std::runtime_error("FMU state: the sensor's noise generator does not read back");
    r.get(d.started);
    for (double* v : {&d.q_prev, &d.theta_prev, &d.q_dot, &d.theta_dot}) r.get(*v);
}

}  // namespace flexarm::fmu
