// A std::vector<double> or a trace column handed to numpy without a copy: the array owns it (shared
// by the translation units of flexarm._core).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "flexarm/sim/recorder.hpp"

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

namespace flexarm_python {

using Array = nanobind::ndarray<nanobind::numpy, double, nanobind::ndim<1>>;

inline Array to_numpy(std::vector<double>&& v) {
    auto* owner = new std::vector<double>(std::move(v));
    nanobind::capsule del(owner, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
    return Array(owner->data(), {owner->size()}, del);
}

/// A trace column handed to numpy without a copy: the array keeps the trace's block alive (every
/// column of a run lies in one block, freed when the last of its arrays goes).
inline Array to_numpy(flexarm::Column&& c) {
    auto* owner = new std::shared_ptr<double>(c.owner());
    nanobind::capsule del(owner, [](void* p) noexcept { delete static_cast<std::shared_ptr<double>*>(p); });
    return Array(c.data(), {c.size()}, del);
}

}  // namespace flexarm_python
