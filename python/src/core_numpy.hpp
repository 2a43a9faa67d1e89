// What the translation units of flexarm._core share: a std::vector<double> handed to numpy without a
// copy (the array owns it) and a run's result as Python objects.
#pragma once

#include <utility>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "flexarm/flexarm.hpp"

namespace flexarm_python {

using Array = nanobind::ndarray<nanobind::numpy, double, nanobind::ndim<1>>;

inline Array to_numpy(std::vector<double>&& v) {
    auto* owner = new std::vector<double>(std::move(v));
    nanobind::capsule del(owner, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
    return Array(owner->data(), {owner->size()}, del);
}

/// (column names, columns dict, summary dict, warnings) of a run.
inline nanobind::tuple result_to_python(flexarm::Result&& res) {
    nanobind::list names;
    nanobind::dict cols;
    for (std::size_t j = 0; j < res.trace.names.size(); ++j) {
        names.append(res.trace.names[j]);
        cols[res.trace.names[j].c_str()] = to_numpy(std::move(res.trace.data[j]));
    }
    nanobind::dict summary;
    flexarm::visit_summary_fields(res.summary, [&](const char* name, const auto& value) { summary[name] = value; });
    flexarm::visit_summary_extras(res.summary, [&](const char* name, const auto& value) { summary[name] = value; });
    return nanobind::make_tuple(names, cols, summary, res.warnings);
}

}  // namespace flexarm_python
