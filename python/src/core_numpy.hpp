// A std::vector<double> handed to numpy without a copy: the array owns it (shared by the
// translation units of flexarm._core).
#pragma once

#include <utility>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

namespace flexarm_python {

using Array = nanobind::ndarray<nanobind::numpy, double, nanobind::ndim<1>>;

inline Array to_numpy(std::vector<double>&& v) {
    auto* owner = new std::vector<double>(std::move(v));
    nanobind::capsule del(owner, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
    return Array(owner->data(), {owner->size()}, del);
}

}  // namespace flexarm_python
