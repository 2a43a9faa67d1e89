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

using flexarm_python::result_to_python;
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

}  // namespace

void bind_batch(nb::module_& m);       // core_batch.cpp
void bind_link_model(nb::module_& m);  // core_link_model.cpp
void bind_sampled(nb::module_& m);     // core_sampled.cpp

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
    m.def("simulate", &simulate, "scenario"_a, "Run a resolved scenario dict: (column names, columns dict, summary dict, warnings).");
    m.def("profile_columns", []() { return flexarm::profile_columns(); }, "Trace columns of the one-joint profile, in CSV order.");
    m.def("stop_statuses", []() {
        std::vector<std::string> out;
        for (const char* s : flexarm::stop_statuses()) out.emplace_back(s);
        return out;
    }, "Every status a run can end with.");
    m.def("_set_arm", [](nb::capsule c) {
        const char* name = c.name();
        if (name == nullptr || std::string(name) != flexarm_python::kArmCapsule) throw nb::type_error("_set_arm takes the capsule flexarm._pinocchio passes");
        const auto* h = static_cast<const flexarm_python::ArmHandle*>(c.data());
        if (h->scenario_size != sizeof(flexarm::Scenario) || h->result_size != sizeof(flexarm::Result))
            throw std::runtime_error("flexarm._pinocchio was built from other sources than flexarm._core: reinstall the package");
        flexarm::arm_simulator() = h->simulate;
    }, "Hands the core the n-joint arm (called by flexarm._pinocchio when it is imported).");
    m.def("_has_arm", []() { return flexarm::arm_simulator() != nullptr; }, "Whether the core runs plant.kind = flexible_joint.");
    m.attr("version") = "0.2.0";
    bind_batch(m);
    bind_link_model(m);
    bind_sampled(m);
}
