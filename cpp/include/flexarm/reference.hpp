// Desired link trajectory: a sum of sines and its first two derivatives (lesson §4, §10).
#pragma once

#include <cmath>
#include <cstddef>

#include "parameters.hpp"

namespace flexarm {

/// q_d, q_d', q_d'' at one instant [rad, rad/s, rad/s²].
template <typename Scalar = double>
struct ReferenceSample {
    Scalar q{0}, q_dot{0}, q_ddot{0};
};

/// (reference parameters, t) => (q_d, q_d', q_d''). Never allocates.
template <typename Scalar = double>
ReferenceSample<Scalar> reference(const ReferenceParameters& r, Scalar t) {
    using std::cos;
    using std::sin;
    ReferenceSample<Scalar> out;
    out.q = Scalar(r.offset);
    const bool phased = !r.phases.empty();
    for (std::size_t i = 0; i < r.amplitudes.size(); ++i) {
        const double a = r.amplitudes[i], w = r.frequencies[i];
        const Scalar arg = w * t + (phased ? r.phases[i] : 0.0);
        const Scalar sn = sin(arg), cs = cos(arg);
        out.q += a * sn;
        out.q_dot += a * w * cs;
        out.q_ddot -= a * w * w * sn;
    }
    return out;
}

}  // namespace flexarm
