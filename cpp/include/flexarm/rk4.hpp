// Classical RK4 on the canonical grid (spec/SEMANTICS.md "Integration").
#pragma once

#include <cstddef>

#include "dynamics.hpp"
#include "projection.hpp"
#include "reference.hpp"
#include "state.hpp"

namespace flexarm {

/// Generic classical RK4 step for f(t, x) with State-like arrays; no heap allocation.
template <typename F, typename Array, typename Scalar>
Array rk4_generic(F&& f, Scalar t, const Array& x, Scalar dt) {
    const Scalar half = Scalar(0.5) * dt;
    Array stage{};
    const Array k1 = f(t, x);
    for (std::size_t i = 0; i < x.size(); ++i) stage[i] = x[i] + half * k1[i];
    const Array k2 = f(t + half, stage);
    for (std::size_t i = 0; i < x.size(); ++i) stage[i] = x[i] + half * k2[i];
    const Array k3 = f(t + half, stage);
    for (std::size_t i = 0; i < x.size(); ++i) stage[i] = x[i] + dt * k3[i];
    const Array k4 = f(t + dt, stage);
    Array next{};
    for (std::size_t i = 0; i < x.size(); ++i) next[i] = x[i] + dt / Scalar(6) * (k1[i] + Scalar(2) * k2[i] + Scalar(2) * k3[i] + k4[i]);
    return next;
}

/// One benchmark step from t_k = k dt: RK4, then clamp J_hat and b_hat to their bounds.
/// `r0` is the reference at t_k; the reference at t_k + dt/2 serves k2 and k3, and the one at
/// t_k + dt is stored in `r1` (a caller may reuse it when t_k + dt equals t_{k+1} bit for bit).
/// `out`, when given, receives the controller's signals at (t_k, x_k).
template <typename Scalar = double>
State<Scalar> rk4_step(const Scenario& sc, Scalar t, const State<Scalar>& x, Scalar dt, const ReferenceSample<Scalar>& r0,
                       ReferenceSample<Scalar>& r1, ControlOutput<Scalar>* out = nullptr) {
    const Scalar half = Scalar(0.5) * dt;
    const ReferenceSample<Scalar> rh = reference<Scalar>(sc.reference, t + half);
    r1 = reference<Scalar>(sc.reference, t + dt);
    const State<Scalar> k1 = closed_loop_derivative<Scalar>(sc, r0, x, out);
    State<Scalar> stage{};
    for (std::size_t i = 0; i < 6; ++i) stage[i] = x[i] + half * k1[i];
    const State<Scalar> k2 = closed_loop_derivative<Scalar>(sc, rh, stage);
    for (std::size_t i = 0; i < 6; ++i) stage[i] = x[i] + half * k2[i];
    const State<Scalar> k3 = closed_loop_derivative<Scalar>(sc, rh, stage);
    for (std::size_t i = 0; i < 6; ++i) stage[i] = x[i] + dt * k3[i];
    const State<Scalar> k4 = closed_loop_derivative<Scalar>(sc, r1, stage);
    State<Scalar> next{};
    for (std::size_t i = 0; i < 6; ++i) next[i] = x[i] + dt / Scalar(6) * (k1[i] + Scalar(2) * k2[i] + Scalar(2) * k3[i] + k4[i]);
    next[kJHat] = clamp_estimate<Scalar>(next[kJHat], sc.adaptation.J_min, sc.adaptation.J_max);
    next[kBHat] = clamp_estimate<Scalar>(next[kBHat], sc.adaptation.b_min, sc.adaptation.b_max);
    return next;
}

/// One benchmark step from t_k (see above), evaluating every reference itself.
template <typename Scalar = double>
State<Scalar> rk4_step(const Scenario& sc, Scalar t, const State<Scalar>& x, Scalar dt, ControlOutput<Scalar>* out = nullptr) {
    ReferenceSample<Scalar> r1;
    return rk4_step<Scalar>(sc, t, x, dt, reference<Scalar>(sc.reference, t), r1, out);
}

}  // namespace flexarm
