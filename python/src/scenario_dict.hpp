// The one reading of a resolved scenario dict (flexarm.scenario's to_dict) into the core's Scenario,
// shared by the extension modules _core and _pinocchio. Not validated: the caller calls validate().
#pragma once

#include <array>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "flexarm/core/describe.hpp"

namespace flexarm_python {

namespace nb = nanobind;

inline flexarm::Scenario to_scenario(const nb::dict& d) {
    flexarm::Scenario sc;
    flexarm::describe(sc, [&](const flexarm::Field& f, auto&& field) {
        using T = std::decay_t<decltype(field)>;
        nb::handle v = *f.section ? nb::handle(d[f.section][f.key]) : nb::handle(d[f.key]);
        if constexpr (std::is_same_v<T, std::optional<double>>) {
            if (nb::isinstance<nb::str>(v)) field.reset();
            else field = nb::cast<double>(v);
        } else if constexpr (std::is_same_v<T, flexarm::Bounds<double>>) {
            const auto x = nb::cast<std::vector<double>>(v);
            if (x.size() != 2) throw flexarm::ValidationError(std::string(f.section) + "." + f.key, "must have 2 entries");
            field.min = x[0];
            field.max = x[1];
        } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
            const auto x = nb::cast<std::vector<double>>(v);
            if (x.size() != 4) throw flexarm::ValidationError(std::string(f.section) + "." + f.key, "must have 4 entries");
            for (std::size_t i = 0; i < 4; ++i) field[i] = x[i];
        } else {
            field = nb::cast<T>(v);
        }
    });
    return sc;
}

}  // namespace flexarm_python
