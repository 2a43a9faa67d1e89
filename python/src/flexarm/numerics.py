"""The numerics of the analyses: formulas of the lesson, the RK4 stability region, finite-difference
Jacobians of the core's closed loop, the reference and the regressor, the windowed Gram matrix.

Below every analysis, the linear models and the figures: it imports numpy and the core only, and reads
a scenario or a run (a Result) by its attributes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from . import _core

if TYPE_CHECKING:  # annotations only
    from .scenario import Scenario
    from .simulation import Result

__all__ = [
    "elastic_frequency", "rk4_amplification", "rk4_step_limit", "closed_loop_jacobian", "plant_jacobian",
    "reference_derivatives", "regressor", "sines", "gram_closed_form", "gram_windowed", "cumtrapz", "trapz",
    "lambda_min", "default_window",
]


def elastic_frequency(link_inertia: float, motor_inertia: float, stiffness: float) -> float:
    """ω_e = sqrt(K (1/J_m + 1/J_ℓ)) [rad/s] (lesson Problem 1)."""
    return math.sqrt(stiffness * (1.0 / motor_inertia + 1.0 / link_inertia))


def rk4_amplification(z: complex | np.ndarray) -> complex | np.ndarray:
    """R(z) = 1 + z + z²/2 + z³/6 + z⁴/24: one RK4 step multiplies the mode e^(λt) by R(λ dt)."""
    return 1 + z + z * z / 2 + z**3 / 6 + z**4 / 24


def rk4_step_limit(eigenvalue: complex, rmax: float = 4.0, n: int = 4000) -> float:
    """The largest h with |R(λh')| <= 1 for every h' in (0, h] [s]; inf for λ = 0, 0 for Re λ > 0.

    The ray z = λh leaves the RK4 stability region once; the crossing is found on a grid of |z| up
    to ``rmax`` (the region lies inside |z| < 3) and refined by bisection.
    """
    lam = complex(eigenvalue)
    mag = abs(lam)
    if mag == 0.0:
        return math.inf
    if lam.real > 1e-12 * mag:
        return 0.0
    u = lam / mag
    r = np.linspace(rmax / n, rmax, n)
    bad = np.nonzero(np.abs(rk4_amplification(u * r)) > 1.0 + 1e-12)[0]
    if len(bad) == 0:
        return math.inf
    i = bad[0]
    if i == 0:
        return 0.0
    lo, hi = r[i - 1], r[i]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if abs(rk4_amplification(u * mid)) <= 1.0 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo / mag


def closed_loop_jacobian(scenario: Scenario | Mapping[str, Any], t: float, x: Sequence[float],
                         rel_step: float = 1e-6) -> np.ndarray:
    """∂f/∂x (4×4) of the continuous closed loop x' = f(t, x; Ĵ, b̂) with the estimates frozen.

    ``x`` = [q, q_dot, theta, theta_dot, J_hat, b_hat]; central finite differences of
    ``_core.derivative`` in the four plant states, step ``rel_step·max(1, |x_j|)``.
    """
    d = scenario.to_dict() if hasattr(scenario, "to_dict") else dict(scenario)
    x = [float(v) for v in x]
    A = np.zeros((4, 4))
    for j in range(4):
        h = rel_step * max(1.0, abs(x[j]))
        xp, xm = list(x), list(x)
        xp[j] += h
        xm[j] -= h
        A[:, j] = (np.asarray(_core.derivative(d, t, xp))[:4] - np.asarray(_core.derivative(d, t, xm))[:4]) / (2 * h)
    return A


def plant_jacobian(scenario: Scenario, x: Sequence[float]) -> np.ndarray:
    """∂f/∂x (4×4) of the plant alone with the input held (what RK4 integrates in a sampled run)."""
    p = scenario.plant
    Jl, Jm, K, D = p.link_inertia, p.motor_inertia, p.stiffness, p.joint_damping
    fl = fm = 0.0
    if p.link_coulomb or p.motor_coulomb:
        fl = p.link_coulomb / p.coulomb_velocity / math.cosh(x[1] / p.coulomb_velocity) ** 2
        fm = p.motor_coulomb / p.coulomb_velocity / math.cosh(x[3] / p.coulomb_velocity) ** 2
    return np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-K / Jl, -(p.link_damping + D + fl) / Jl, K / Jl, D / Jl],
        [0.0, 0.0, 0.0, 1.0],
        [K / Jm, D / Jm, -K / Jm, -(p.motor_damping + D + fm) / Jm],
    ])


def reference_derivatives(scenario: Scenario, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d, q_d', q_d'' of q_d = offset + Σ a_i sin(ω_i t + φ_i) at the times t."""
    r = scenario.reference
    t = np.asarray(t, dtype=float)
    q, qd, qdd = np.full_like(t, r.offset), np.zeros_like(t), np.zeros_like(t)
    phases = list(r.phases) if r.phases else [0.0] * len(r.amplitudes)
    for a, w, ph in zip(r.amplitudes, r.frequencies, phases):
        arg = w * t + ph
        q += a * np.sin(arg)
        qd += a * w * np.cos(arg)
        qdd -= a * w * w * np.sin(arg)
    return q, qd, qdd


def regressor(result: Result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q̈_r, q̇_r, s) along the run from the true state: q̇_r = q̇_d − λe, q̈_r = q̈_d − λė, s = q̇ − q̇_r."""
    sc = result.scenario
    lam = sc.controller.lambda_
    qd, qd_dot, qd_ddot = reference_derivatives(sc, result.t)
    e, e_dot = result.q - qd, result.q_dot - qd_dot
    q_dot_r = qd_dot - lam * e
    q_ddot_r = qd_ddot - lam * e_dot
    return q_ddot_r, q_dot_r, result.q_dot - q_dot_r


def sines(scenario: Scenario) -> list[tuple[float, float, float]]:
    """(a_i, ω_i, φ_i) of the reference's sines with a_i, ω_i != 0."""
    r = scenario.reference
    phases = list(r.phases) if r.phases else [0.0] * len(r.amplitudes)
    return [(a, w, ph) for a, w, ph in zip(r.amplitudes, r.frequencies, phases) if a != 0.0 and w != 0.0]


def _window_mean(kind: str, alpha: float, beta: np.ndarray, t: np.ndarray, W: float) -> np.ndarray:
    """(1/W) ∫_{t−W}^{t} cos(ατ + β) dτ (kind "cos") or sin(...) (kind "sin"), exactly."""
    if alpha == 0.0:
        return (np.cos(beta) if kind == "cos" else np.sin(beta)) * np.ones_like(t)
    if kind == "cos":
        return (np.sin(alpha * t + beta) - np.sin(alpha * (t - W) + beta)) / (alpha * W)
    return (np.cos(alpha * (t - W) + beta) - np.cos(alpha * t + beta)) / (alpha * W)


def gram_closed_form(scenario: Scenario, t: np.ndarray | float, window: float | None) -> np.ndarray:
    """G(t) = (1/W) ∫_{t−W}^{t} φ_d φ_dᵀ dτ for φ_d = [q̈_d, q̇_d] of a sum of sines, exactly (…×2×2).

    With θ_i = ω_i τ + φ_i: q̇_d = Σ a_i ω_i cos θ_i, q̈_d = −Σ a_i ω_i² sin θ_i, and each product of
    two sinusoids is half the sum of the sinusoids at ω_i ± ω_j, whose window means are integrated in
    closed form. ``window=None`` is the long-window limit: for distinct frequencies
    G∞ = diag(Σ a_i² ω_i⁴ / 2, Σ a_i² ω_i² / 2).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    G = np.zeros(t.shape + (2, 2))
    terms = sines(scenario)
    if window is None:
        for i, (ai, wi, pi) in enumerate(terms):
            for j, (aj, wj, pj) in enumerate(terms):
                if wi != wj:
                    continue
                cc = 0.5 * math.cos(pi - pj)  # mean of cos θ_i cos θ_j
                ss = 0.5 * math.cos(pi - pj)
                sc = 0.5 * math.sin(pi - pj)  # mean of sin θ_i cos θ_j
                G[..., 0, 0] += ai * aj * wi**2 * wj**2 * ss
                G[..., 1, 1] += ai * aj * wi * wj * cc
                G[..., 0, 1] += -ai * aj * wi**2 * wj * sc
        G[..., 1, 0] = G[..., 0, 1]
        return G
    W = float(window)
    for ai, wi, pi in terms:
        for aj, wj, pj in terms:
            dm = _window_mean("cos", wi - wj, (pi - pj) + 0 * t, t, W)
            dp = _window_mean("cos", wi + wj, (pi + pj) + 0 * t, t, W)
            sp = _window_mean("sin", wi + wj, (pi + pj) + 0 * t, t, W)
            sm = _window_mean("sin", wi - wj, (pi - pj) + 0 * t, t, W)
            G[..., 0, 0] += ai * aj * wi**2 * wj**2 * 0.5 * (dm - dp)  # sin θi sin θj
            G[..., 1, 1] += ai * aj * wi * wj * 0.5 * (dm + dp)  # cos θi cos θj
            G[..., 0, 1] += -ai * aj * wi**2 * wj * 0.5 * (sp + sm)  # sin θi cos θj
    G[..., 1, 0] = G[..., 0, 1]
    return G


def cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """∫_{t_0}^{t_k} y dt by the trapezoid rule, at every sample (0 at the first)."""
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def gram_windowed(t: np.ndarray, phi1: np.ndarray, phi2: np.ndarray, window: float,
                  at: np.ndarray) -> np.ndarray:
    """G(t) = (1/W) ∫_{t−W}^{t} φφᵀ dτ from sampled φ = [φ1, φ2] (trapezoid), at the times ``at`` >= W."""
    c11, c12, c22 = cumtrapz(phi1 * phi1, t), cumtrapz(phi1 * phi2, t), cumtrapz(phi2 * phi2, t)

    def window_integral(c):
        return np.interp(at, t, c) - np.interp(at - window, t, c)

    G = np.zeros((len(at), 2, 2))
    G[:, 0, 0], G[:, 0, 1], G[:, 1, 1] = (window_integral(c) / window for c in (c11, c12, c22))
    G[:, 1, 0] = G[:, 0, 1]
    return G


def lambda_min(G: np.ndarray) -> np.ndarray:
    """The smaller eigenvalue of each symmetric 2×2 matrix G[..., :, :]."""
    a, b, c = G[..., 0, 0], G[..., 0, 1], G[..., 1, 1]
    return 0.5 * (a + c) - np.sqrt(0.25 * (a - c) ** 2 + b * b)


def trapz(y: np.ndarray, t: np.ndarray) -> float:
    """∫ y dt by the trapezoid rule (0 for fewer than two samples)."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def default_window(scenario: Scenario) -> float:
    """The longest period of the reference's sines (5 s without any), at most half the horizon."""
    ws = [w for _, w, _ in sines(scenario)]
    W = 2 * math.pi / min(ws) if ws else 5.0
    return min(W, 0.5 * scenario.sim.t_final)
