// flexarm._core: nanobind bindings of the C++ core. The Python side passes a fully resolved,
// type-checked scenario dict (flexarm.scenario); the numeric rules are Scenario::validate()'s.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <optional>
#include <utility>
#include <vector>

#include "flexarm/flexarm.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

flexarm::Scenario to_scenario(const nb::dict& d) {
    flexarm::Scenario sc;
    sc.name = nb::cast<std::string>(d["name"]);
    flexarm::assign_scenario_fields(
        sc, [&](const char* section, const char* key) { return nb::cast<double>(d[section][key]); },
        [&](const char* section, const char* key) { return nb::cast<std::vector<double>>(d[section][key]); });
    return sc;
}

using Array = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

Array to_numpy(std::vector<double>&& v) {
    auto* owner = new std::vector<double>(std::move(v));
    nb::capsule del(owner, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
    return Array(owner->data(), {owner->size()}, del);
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

nb::tuple simulate(const nb::dict& d) {
    const flexarm::Scenario sc = to_scenario(d);
    sc.validate();
    flexarm::Result res;
    {
        nb::gil_scoped_release release;  // lets sweeps run scenarios on threads
        res = flexarm::simulate(sc);
    }
    nb::dict cols;
    const auto& names = flexarm::Trace::columns();
    const auto data = res.trace.column_data();
    for (std::size_t j = 0; j < names.size(); ++j) cols[names[j].c_str()] = to_numpy(std::move(*data[j]));
    nb::dict summary;
    flexarm::visit_summary_fields(res.summary, [&](const char* name, const auto& value) { summary[name] = value; });
    return nb::make_tuple(cols, summary);
}

std::vector<double> derivative(const nb::dict& d, double t, const std::vector<double>& x) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const flexarm::State<double> s{x[0], x[1], x[2], x[3], x[4], x[5]};
    const auto dx = flexarm::closed_loop_derivative<double>(sc, flexarm::reference<double>(sc.reference, t), s);
    return {dx.begin(), dx.end()};
}

std::vector<double> step(const nb::dict& d, double t, const std::vector<double>& x, double dt) {
    if (x.size() != 6) throw nb::value_error("x must have 6 entries [q, q_dot, theta, theta_dot, J_hat, b_hat]");
    const flexarm::Scenario sc = to_scenario(d);
    const auto next = flexarm::rk4_step<double>(sc, t, {x[0], x[1], x[2], x[3], x[4], x[5]}, dt);
    return {next.begin(), next.end()};
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "C++ core of flexarm (header-only, see cpp/include/flexarm)";
    m.def("check", &check, "scenario"_a, "(key, rule) of the first broken numeric rule, or None.");
    m.def("simulate", &simulate, "scenario"_a, "Run a resolved scenario dict: (columns dict of numpy arrays, summary dict).");
    m.def("derivative", &derivative, "scenario"_a, "t"_a, "x"_a, "Closed-loop derivative x' at (t, x).");
    m.def("rk4_step", &step, "scenario"_a, "t"_a, "x"_a, "dt"_a, "One canonical RK4 step with the estimate clamp.");
    m.def("columns", []() { return flexarm::Trace::columns(); }, "Trace column names, seed columns first.");
    m.attr("version") = "0.1.0";
}
