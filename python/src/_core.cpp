// flexarm._core: nanobind bindings of the C++ core. The Python side passes a fully resolved,
// type-checked scenario dict (flexarm.scenario); the numeric rules are Scenario::validate()'s.
// describe() hands Python the description table, so keys, kinds, units, rules and defaults are
// written once, in cpp/include/flexarm/core/describe.hpp.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arm_handle.hpp"
#include "core_numpy.hpp"
#include "flexarm/flexarm.hpp"
#include "scenario_dict.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

const char* kind_name(flexarm::Kind k) {
    switch (k) {
        case flexarm::Kind::number: return "number";
        case flexarm::Kind::integer: return "integer";
        case flexarm::Kind::bounds: return "bounds";
        case flexarm::Kind::list: return "list";
        case flexarm::Kind::state: return "state";
        case flexarm::Kind::choice: return "choice";
        case flexarm::Kind::number_or_plant: return "number_or_plant";
        case flexarm::Kind::text: return "text";
    }
    return "?";
}

const char* rule_name(flexarm::Rule r) {
    switch (r) {
        case flexarm::Rule::any: return "any";
        case flexarm::Rule::positive: return "positive";
        case flexarm::Rule::nonnegative: return "nonnegative";
    }
    return "?";
}

/// A field's value as a Python object.
template <typename T>
nb::object to_python(const T& v) {
    using U = std::decay_t<T>;
    if constexpr (std::is_same_v<U, std::optional<double>>) return v ? nb::cast(*v) : nb::cast("plant");
    else if constexpr (std::is_same_v<U, flexarm::Bounds<const double>>) return nb::cast(std::vector<double>{v.min, v.max});
    else if constexpr (std::is_same_v<U, std::array<double, 4>>) return nb::cast(std::vector<double>(v.begin(), v.end()));
    else return nb::cast(v);
}

/// The description table: one dict per key, with its default.
nb::list describe() {
    nb::list out;
    const flexarm::Scenario defaults;
    flexarm::describe(defaults, [&](const flexarm::Field& f, const auto& value) {
        nb::dict d;
        d["section"] = f.section;
        d["key"] = f.key;
        d["kind"] = kind_name(f.kind);
        d["rule"] = rule_name(f.rule);
        d["unit"] = f.unit;
        d["core"] = f.core;
        d["choices"] = f.choices;
        d["doc"] = f.doc;
        d["default"] = to_python(value);
        out.append(d);
    });
    return out;
}

nb::list sections() {
    nb::list out;
    for (const auto& s : flexarm::kSections) out.append(nb::make_tuple(s.name, s.doc, s.core));
    return out;
}

std::vector<std::string> cross_field_rules() { return flexarm::cross_field_rules(); }

using flexarm_python::to_scenario;

using flexarm_python::to_numpy;

/// (key, rule) of the first key whose own rule (not a cross-field rule) is broken, or None.
std::optional<std::pair<std::string, std::string>> check_fields(const nb::dict& d) {
    try {
        const flexarm::Scenario sc = to_scenario(d);
        flexarm::describe(sc, flexarm::detail::FieldChecker{});
    } catch (const flexarm::ValidationError& e) {
        return std::make_pair(e.key(), e.rule());
    }
    return std::nullopt;
}

/// (key, rule) of the first broken rule, or None.
std::optional<std::pair<std::string, std::string>> check(const nb::dict& d) {
    try {
        to_scenario(d).validate();
    } catch (const flexarm::ValidationError& e) {
        return std::make_pair(e.key(), e.rule());
    }
    return std::nullopt;
}

nb::tuple result_to_python(flexarm::Result&& res) {
    nb::list names;
    nb::dict cols;
    for (std::size_t j = 0; j < res.trace.names.size(); ++j) {
        names.append(res.trace.names[j]);
        cols[res.trace.names[j].c_str()] = to_numpy(std::move(res.trace.data[j]));
    }
    nb::dict summary;
    flexarm::visit_summary_fields(res.summary, [&](const char* name, const auto& value) { summary[name] = value; });
    flexarm::visit_summary_extras(res.summary, [&](const char* name, const auto& value) { summary[name] = value; });
    return nb::make_tuple(names, cols, summary, res.warnings);
}

/// The flexible link's modal model, as the core builds it for a scenario (plant.kind = flexible_link):
/// the clamped basis, the model's frequencies and modes on its hub, the exact hub roots of the frequency
/// equation (`exact_modes` of them), the drive train's frequencies (omega_drive: with plant.drive = elastic
/// those of motor, joint and link) and the clamped shapes phi_i(x) sampled at x = xi L.
nb::dict link_model(const nb::dict& d, int exact_modes, const std::vector<double>& xi) {
    const flexarm::Scenario sc = to_scenario(d);
    sc.validate();
    flexarm::validate_link_modes(sc);
    const flexarm::FlexibleLink m(sc.plant);
    const int r = m.r;
    nb::dict out;
    auto vec = [](const Eigen::VectorXd& v) { return to_numpy(std::vector<double>(v.data(), v.data() + v.size())); };
    out["M_qq"] = m.modal.M_qq;
    out["M_qe"] = vec(m.modal.M_qe);
    out["beta_clamped"] = vec(m.modal.beta);
    out["omega_clamped"] = vec(m.modal.omega);
    out["phi_tip"] = vec(m.modal.phi_tip);
    out["phi_tip_slope"] = vec(m.modal.phi_tip_slope);
    out["phi_root_curvature"] = vec(m.modal.phi_root_curv);
    out["frequency_scale"] = m.geometry.frequency_scale();
    // Eigen's solvers through core/linalg.hpp, compiled once in core_linalg.cpp.
    const flexarm::linalg::GeneralizedEigen es = flexarm::linalg::generalized_eigen(m.modal.stiffness_matrix(), m.modal.mass_matrix());
    Eigen::VectorXd w = es.values.cwiseMax(0.0).cwiseSqrt();
    out["omega_model_hub"] = vec(w.tail(r));
    std::vector<double> vecs;  // (r + 1) x r, column i the mode of omega_model_hub[i], row-major
    for (int a = 0; a <= r; ++a)
        for (int i = 1; i <= r; ++i) vecs.push_back(es.vectors(a, i));
    out["modes_model_hub"] = to_numpy(std::move(vecs));
    // The whole drive train (with an elastic drive: motor, joint and link, the motor free; else the same).
    const Eigen::VectorXd wd = flexarm::linalg::generalized_eigenvalues(m.stiffness_matrix(), m.mass_matrix()).cwiseMax(0.0).cwiseSqrt();
    out["omega_drive"] = vec(wd.tail(m.dofs() - 1));
    const std::vector<double> roots = flexarm::beam::roots(m.geometry.on_hub(), exact_modes);
    std::vector<double> beta_hub(roots), omega_hub;
    for (double b : roots) omega_hub.push_back(b * b * m.geometry.frequency_scale());
    out["beta_hub"] = to_numpy(std::move(beta_hub));
    out["omega_hub"] = to_numpy(std::move(omega_hub));
    std::vector<double> shapes;  // r x len(xi), row-major, [1/sqrt(kg)]
    const double s = 1.0 / std::sqrt(m.geometry.mass);
    for (int i = 0; i < r; ++i)
        for (double x : xi) shapes.push_back(m.modal.shapes[static_cast<std::size_t>(i)](x) * s);
    out["shapes"] = to_numpy(std::move(shapes));
    return out;
}

nb::tuple simulate(const nb::dict& d) {
    const flexarm::Scenario sc = to_scenario(d);
    sc.validate();
    flexarm::Result res;
    {
        nb::gil_scoped_release release;  // lets sweeps run scenarios on threads
        res = flexarm::simulate(sc);
    }
    return result_to_python(std::move(res));
}

std::vector<double> derivative(const nb::dict& d, double t, const std::vector<double>& x) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const flexarm::LoopModel L(sc);
    const flexarm::LoopSignals S(L);
    flexarm::LoopModel::State X, Xd;
    for (int i = 0; i < 6; ++i) X[i] = x[static_cast<std::size_t>(i)];
    flexarm::with_joint_law(L, [&](const auto& law) {  // the lesson's law, or controller.kind's (control/registry.hpp)
        if constexpr (std::decay_t<decltype(law)>::nx == 2) flexarm::joint_derivative(L, S, law, t, flexarm::reference(sc.reference, t), X, Xd);
    });
    return {Xd.data(), Xd.data() + 6};
}

std::vector<double> step(const nb::dict& d, double t, const std::vector<double>& x, double dt) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const flexarm::LoopModel L(sc);
    const flexarm::LoopSignals S(L);
    using X = flexarm::LoopModel::State;
    X x0, next;
    for (int i = 0; i < 6; ++i) x0[i] = x[static_cast<std::size_t>(i)];
    const auto r0 = flexarm::reference(sc.reference, t), rh = flexarm::reference(sc.reference, t + 0.5 * dt),
               r1 = flexarm::reference(sc.reference, t + dt);
    flexarm::Rk4Data<X> w;
    flexarm::with_joint_law(L, [&](const auto& law) {  // the lesson's law, or controller.kind's (control/registry.hpp)
        if constexpr (std::decay_t<decltype(law)>::nx == 2) {
            flexarm::rk4_step(
                [&](int stage, double ts, const X& xs, X& xd) { flexarm::joint_derivative(L, S, law, ts, stage == 0 ? r0 : (stage == 3 ? r1 : rh), xs, xd); },
                t, x0, dt, w, next);
            law.post_step(next.template tail<2>());
        }
    });
    return {next.data(), next.data() + 6};
}

/// The arm's handle, once flexarm._pinocchio handed it over (_set_arm).
const flexarm_python::ArmHandle*& arm_handle() {
    static const flexarm_python::ArmHandle* h = nullptr;
    return h;
}

/// The sampled loop of any plant kind driven from Python, one controller sample at a time
/// (flexarm::ExternalRun): the one joint, the flexible link, the n-joint arm (with flexarm._pinocchio).
class PySampledRun {
public:
    explicit PySampledRun(const nb::dict& d) : sc_(to_scenario(d)) {
        sc_.validate();
        if (sc_.controller.sample_period <= 0.0)
            throw flexarm::ValidationError("controller.sample_period", "must be > 0 for a controller of your own (it runs sampled)");
        if (sc_.plant.kind == "flexible_joint_1") {
            run_ = std::make_unique<flexarm::JointExternalRun>(sc_);
        } else if (sc_.plant.kind == "flexible_link") {
            run_ = flexarm::link_external_run(sc_);
        } else if (sc_.plant.kind == "flexible_joint") {
            if (arm_handle() == nullptr)
                throw flexarm::ValidationError("plant.kind", "flexible_joint needs flexarm built with Pinocchio (make arm), and flexarm._pinocchio imported");
            run_ = arm_handle()->external_run(sc_);
        } else {  // a kind without a loop here would run as another, silently
            throw flexarm::ValidationError("plant.kind", "a controller of your own runs flexible_joint_1, flexible_link or flexible_joint (got '" +
                                                             sc_.plant.kind + "')");
        }
        n_ = static_cast<std::size_t>(run_->joints());
        ne_ = run_->estimate_names().size();
    }
    bool done() const { return run_->done(); }
    double time() const { return run_->time(); }
    int joints() const { return run_->joints(); }
    std::vector<std::string> estimate_names() const { return run_->estimate_names(); }
    std::vector<double> measurement() const { return run_->measurement(); }
    std::vector<double> reference() const { return run_->reference(); }
    std::vector<std::pair<std::string, std::vector<double>>> parameters() const { return run_->parameters(); }
    void advance(const std::vector<double>& u, const std::vector<double>& filtered_error, const std::vector<double>& desired_torque,
                 const std::vector<double>& estimates) {
        if (run_->done()) throw flexarm::ValidationError("advance", "the run is done: call finish()");
        auto sized = [](const char* name, const std::vector<double>& v, std::size_t n) {
            if (v.size() != n)
                throw flexarm::ValidationError(name, "must have " + std::to_string(n) + " entries (got " + std::to_string(v.size()) + ")");
        };
        sized("u", u, n_);
        sized("filtered_error", filtered_error, n_);
        sized("desired_torque", desired_torque, n_);
        sized("estimates", estimates, ne_);
        for (double v : u)
            if (!std::isfinite(v)) throw flexarm::ValidationError("u", "must be a finite number (got " + flexarm::detail::show(v) + ")");
        run_->advance(u.data(), filtered_error.data(), desired_torque.data(), estimates.data());
    }
    nb::tuple finish() {
        if (!run_->done()) throw flexarm::ValidationError("finish", "the run is not done: advance it until done()");
        if (finished_) throw flexarm::ValidationError("finish", "called twice: the run's result was returned already");
        finished_ = true;
        return result_to_python(run_->finish());
    }

private:
    flexarm::Scenario sc_;
    std::unique_ptr<flexarm::ExternalRun> run_;
    std::size_t n_{1}, ne_{2};
    bool finished_{false};
};

}  // namespace

void bind_batch(nb::module_& m);  // core_batch.cpp

NB_MODULE(_core, m) {
    m.doc() = "C++ core of flexarm (header-only, see cpp/include/flexarm)";
    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const flexarm::ValidationError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });
    m.def("describe", &describe, "The description table: one dict per scenario key (section, key, kind, rule, unit, core, choices, doc, default).");
    m.def("sections", &sections, "(name, description, core) of each scenario section, in schema order.");
    m.def("cross_field_rules", &cross_field_rules, "The cross-field rules validate() enforces (the schema's x-rules).");
    m.def("check_fields", &check_fields, "scenario"_a, "(key, rule) of the first key breaking its own rule, or None.");
    m.def("check", &check, "scenario"_a, "(key, rule) of the first broken rule, or None.");
    m.def("link_model", &link_model, "scenario"_a, "exact_modes"_a, "xi"_a,
          "The flexible link's modal model for a scenario: clamped basis, model frequencies and modes on the hub, exact hub roots, shapes at xi.");
    m.def("simulate", &simulate, "scenario"_a, "Run a resolved scenario dict: (column names, columns dict, summary dict, warnings).");
    m.def("derivative", &derivative, "scenario"_a, "t"_a, "x"_a, "Continuous closed-loop derivative x' at (t, x), x = [q, q_dot, theta, theta_dot, J_hat, b_hat].");
    m.def("rk4_step", &step, "scenario"_a, "t"_a, "x"_a, "dt"_a, "One canonical RK4 step with the estimate clamp.");
    m.def("profile_columns", []() { return flexarm::profile_columns(); }, "Trace columns of the one-joint profile, in CSV order.");
    m.def("stop_statuses", []() {
        std::vector<std::string> out;
        for (const char* s : flexarm::stop_statuses()) out.emplace_back(s);
        return out;
    }, "Every status a run can end with.");
    nb::class_<PySampledRun>(m, "SampledRun", "The sampled closed loop of any plant kind, advanced one controller sample at a time.")
        .def(nb::init<const nb::dict&>(), "scenario"_a)
        .def("done", &PySampledRun::done)
        .def("time", &PySampledRun::time, "t of the current controller sample [s].")
        .def("joints", &PySampledRun::joints, "n: the entries of u (1 for the one joint and the link).")
        .def("estimate_names", &PySampledRun::estimate_names, "The estimate columns advance() records, in its order.")
        .def("measurement", &PySampledRun::measurement, "[q (n), q_dot (n), theta (n), theta_dot (n)] as the sensors give them now.")
        .def("reference", &PySampledRun::reference, "[q_d (n), q_d' (n), q_d'' (n)] now.")
        .def("parameters", &PySampledRun::parameters, "(name, values) of the loop's controller parameters as the core resolved them.")
        .def("advance", &PySampledRun::advance, "u"_a, "filtered_error"_a, "desired_torque"_a, "estimates"_a,
             "Apply the command u [n] (held, delayed, saturated) and integrate to the next sample; the other values are recorded.")
        .def("finish", &PySampledRun::finish, "(column names, columns dict, summary dict, warnings) after done().");
    m.def("_set_arm", [](nb::capsule c) {
        const char* name = c.name();
        if (name == nullptr || std::string(name).rfind("flexarm.ArmHandle", 0) != 0) throw nb::type_error("_set_arm takes the capsule flexarm._pinocchio passes");
        const auto* h = static_cast<const flexarm_python::ArmHandle*>(c.data());
        if (std::string(name) != flexarm_python::kArmCapsule || h->handle_size != sizeof(flexarm_python::ArmHandle) ||
            h->scenario_size != sizeof(flexarm::Scenario) ||
            h->result_size != sizeof(flexarm::Result))
            throw std::runtime_error("flexarm._pinocchio was built from other sources than flexarm._core: reinstall the package");
        flexarm::arm_simulator() = h->simulate;
        arm_handle() = h;
    }, "Hands the core the n-joint arm (called by flexarm._pinocchio when it is imported).");
    m.def("_has_arm", []() { return flexarm::arm_simulator() != nullptr; }, "Whether the core runs plant.kind = flexible_joint.");
    m.attr("version") = "0.2.0";
    bind_batch(m);
}
