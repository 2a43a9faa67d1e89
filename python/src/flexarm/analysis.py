"""Analyses of a run: what an engineer checks before trusting the adaptive controller (docs/analysis.md).

    >>> import flexarm.analysis as fa
    >>> a = fa.analyze("benchmark")          # a Result, a Scenario, a built-in name or a file
    >>> round(a.elastic_frequency, 2)
    30.24
    >>> a.bounds.lesson_holds                # the lesson's pointwise radius of Problem 3
    False
    >>> a.bounds.mean_square_holds and a.bounds.pointwise_holds
    True

Each part is one dataclass: the bandwidth-separation checks (``a.bandwidth``), the RK4 step-size
stability of the linearised closed loop (``a.step``), the Lyapunov function and its identity
(``a.lyapunov``), the ultimate bounds of Problem 3 (``a.bounds``), the excitation of the regressor
(``a.excitation``) and the warnings (``a.warnings``). ``a.to_dict()`` is JSON-ready, ``a.report()``
is the text report, ``a.plot(out_dir)`` writes the figures.

Command line: ``flexarm analyze [SCENARIO] [--set KEY=VALUE ...] [--t0 S] [--window S]
[--out DIR] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from . import _core
from .scenario import Scenario, ScenarioError, load_scenario, parse_override
from .simulation import Result, simulate

__all__ = [
    "Analysis", "Check", "StepStability", "Lyapunov", "UltimateBounds", "Excitation", "analyze",
    "elastic_frequency", "rk4_amplification", "rk4_step_limit", "closed_loop_jacobian", "reference_derivatives",
    "regressor", "gram_closed_form", "gram_windowed", "main",
]

#: Steps per elastic period the integration step must give (the resolution rule dt <= 2π/(20 ω_e)).
STEPS_PER_ELASTIC_PERIOD = 20
#: Controller samples per elastic period below which the core warns (core/validate.hpp).
SAMPLES_PER_ELASTIC_PERIOD = 10
#: Separation factors: a fast loop should be this many times faster than the loop it serves.
SEPARATION_OK, SEPARATION_MARGINAL = 5.0, 2.0
#: Least damping ratio of the frozen closed loop below which the loop is called lightly damped.
DAMPING_MARGINAL = 0.1


# --------------------------------------------------------------------------------------------
# Formulas
# --------------------------------------------------------------------------------------------

def elastic_frequency(link_inertia: float, motor_inertia: float, stiffness: float) -> float:
    """ω_e = sqrt(K (1/J_m + 1/J_ℓ)) [rad/s] (lesson Problem 1)."""
    return math.sqrt(stiffness * (1.0 / motor_inertia + 1.0 / link_inertia))


def rk4_amplification(z: complex | np.ndarray) -> complex | np.ndarray:
    """R(z) = 1 + z + z²/2 + z³/6 + z⁴/24: one RK4 step multiplies the mode e^(λt) by R(λ dt)."""
    return 1 + z + z * z / 2 + z**3 / 6 + z**4 / 24


#: The most samples the step-size check linearises (``analyze(points=...)``, ``--points``).
MAX_POINTS = 10_000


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
    d = scenario.to_dict() if isinstance(scenario, Scenario) else dict(scenario)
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


def _sines(scenario: Scenario) -> list[tuple[float, float, float]]:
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
    sines = _sines(scenario)
    if window is None:
        for i, (ai, wi, pi) in enumerate(sines):
            for j, (aj, wj, pj) in enumerate(sines):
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
    for ai, wi, pi in sines:
        for aj, wj, pj in sines:
            dm = _window_mean("cos", wi - wj, (pi - pj) + 0 * t, t, W)
            dp = _window_mean("cos", wi + wj, (pi + pj) + 0 * t, t, W)
            sp = _window_mean("sin", wi + wj, (pi + pj) + 0 * t, t, W)
            sm = _window_mean("sin", wi - wj, (pi - pj) + 0 * t, t, W)
            G[..., 0, 0] += ai * aj * wi**2 * wj**2 * 0.5 * (dm - dp)  # sin θi sin θj
            G[..., 1, 1] += ai * aj * wi * wj * 0.5 * (dm + dp)  # cos θi cos θj
            G[..., 0, 1] += -ai * aj * wi**2 * wj * 0.5 * (sp + sm)  # sin θi cos θj
    G[..., 1, 0] = G[..., 0, 1]
    return G


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def gram_windowed(t: np.ndarray, phi1: np.ndarray, phi2: np.ndarray, window: float,
                  at: np.ndarray) -> np.ndarray:
    """G(t) = (1/W) ∫_{t−W}^{t} φφᵀ dτ from sampled φ = [φ1, φ2] (trapezoid), at the times ``at`` >= W."""
    c11, c12, c22 = _cumtrapz(phi1 * phi1, t), _cumtrapz(phi1 * phi2, t), _cumtrapz(phi2 * phi2, t)

    def window_integral(c):
        return np.interp(at, t, c) - np.interp(at - window, t, c)

    G = np.zeros((len(at), 2, 2))
    G[:, 0, 0], G[:, 0, 1], G[:, 1, 1] = (window_integral(c) / window for c in (c11, c12, c22))
    G[:, 1, 0] = G[:, 0, 1]
    return G


def _lambda_min(G: np.ndarray) -> np.ndarray:
    a, b, c = G[..., 0, 0], G[..., 0, 1], G[..., 1, 1]
    return 0.5 * (a + c) - np.sqrt(0.25 * (a - c) ** 2 + b * b)


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def _f(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Check:
    """One bandwidth-separation item: a measured value against its requirement."""

    name: str
    key: str  #: the scenario key to change when it fails ("" when none)
    value: float
    requirement: str
    verdict: str  #: "ok", "marginal", "fail" or "n/a"
    detail: str
    change: str = ""  #: what to change when the verdict is not "ok"


@dataclass(frozen=True)
class StepStability:
    """RK4 step-size stability of the linearised closed loop (estimates frozen)."""

    dt: float
    loop: str  #: "closed loop (continuous control)" or "plant alone (sampled control)"
    eigenvalues_initial: tuple  #: eigenvalues at t = 0 [1/s]
    dt_max_initial: float  #: largest stable RK4 step at t = 0 [s]
    dt_max: float  #: largest stable RK4 step over every checked point [s]
    limiting_time: float  #: where dt_max is set [s]
    limiting_eigenvalue: complex
    amplification: float  #: max |R(λ dt)| over the checked points at the scenario's dt
    max_real_part: float  #: max Re λ of the frozen loop along the run (> 0: unstable frozen loop)
    min_damping: float  #: least damping ratio −Re λ/|λ| of an oscillatory mode along the run
    points: int
    times: np.ndarray = field(repr=False)
    dt_max_along: np.ndarray = field(repr=False)
    max_real_along: np.ndarray = field(repr=False)

    @property
    def stable(self) -> bool:
        return self.dt <= self.dt_max


@dataclass(frozen=True)
class Lyapunov:
    """V = ½J_ℓs² + J̃²/(2γ_J) + b̃²/(2γ_b) and V̇ = −(k_s + b_ℓ)s² + sε_τ along the run."""

    applicable: bool
    reason: str
    V0: float
    V_final: float
    max_residual: float  #: max |dV/dt − (−(k_s+b_ℓ)s² + sε_τ)| over the run
    max_residual_full: float  #: the same with the link-side torques and the projection term added
    max_Vdot: float  #: max |dV/dt| (scale of the residuals)
    integral_residual: float  #: max |V(t) − V(0) − ∫ identity| relative to max V
    t: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)
    Vdot: np.ndarray = field(repr=False)  #: dV/dt by central differences of the sampled V
    identity: np.ndarray = field(repr=False)  #: −(k_s+b_ℓ)s² + sε_τ
    extra: np.ndarray = field(repr=False)  #: s·δ_ℓ + projection/leakage/freeze term


@dataclass(frozen=True)
class UltimateBounds:
    """Problem 3 measured: the lesson's pointwise radius, the mean-square bound, the pointwise bound with J̃, b̃."""

    t0: float  #: the transient skipped for the pointwise radii [s]
    c: float  #: k_s + b_ℓ
    eps_bar: float  #: max |ε_τ| over the whole run
    eps_bar_t0: float  #: max |ε_τ| over t >= t0
    max_s_t0: float  #: max |s| over t >= t0
    lesson_radius: float  #: ε̄(t>=t0)/(k_s + b_ℓ)
    lesson_holds: bool
    lesson_violation_fraction: float  #: share of samples t >= t0 with |s| above the lesson radius
    mean_square: float  #: (1/T) ∫₀ᵀ s²
    mean_square_bound: float  #: 2V(0)/((k_s+b_ℓ)T) + ε̄²/(k_s+b_ℓ)²
    mean_square_bound_l2: float  #: (2V(0)/(k_s+b_ℓ) + ∫ε_τ²/(k_s+b_ℓ)²)/T
    mean_square_holds: bool
    pointwise_radius: float  #: sup_{t>=t0} |J̃q̈_r + b̃q̇_r + ε_τ| / (k_s + b_ℓ)
    pointwise_holds: bool  #: |s(t)| <= |s(t0)|e^(−(k_s+b_ℓ)(t−t0)/J_ℓ) + sup|w|/(k_s+b_ℓ) at every sample
    a_priori_radius: float  #: (ε̄ + J̃_box max|q̈_r| + b̃_box max|q̇_r|)/(k_s + b_ℓ) over t >= t0
    a_priori_holds: bool
    parameter_term_t0: float  #: sup_{t>=t0} |J̃q̈_r + b̃q̇_r|, the term the lesson's argument drops


@dataclass(frozen=True)
class Excitation:
    """Problem 4: the windowed Gram matrix of φ = [q̈_r, q̇_r] over time, against the closed form."""

    window: float  #: W [s]
    lambda_min_run: float  #: min over t >= t0 + W of λ_min(G_W(t)) from the run's φ
    lambda_min_closed_form: float  #: the same for φ_d = [q̈_d, q̇_d], from the closed form
    lambda_min_long_window: float  #: λ_min(G∞) from the closed form
    closed_form_error: float  #: max |G_W(φ_d sampled) − G_W closed form| (checks the formula)
    run_vs_closed_form: float  #: max |λ_min run − λ_min closed form| / λ_max(G∞) over t >= t0 + W
    time_constants: tuple  #: ideal-loop averaged convergence time constants (k_s+b_ℓ)/eig(Γ^½G∞Γ^½) [s]
    verdict: str
    t: np.ndarray = field(repr=False)
    lambda_min: np.ndarray = field(repr=False)
    lambda_min_reference: np.ndarray = field(repr=False)

    @property
    def exciting(self) -> bool:
        return self.verdict.startswith("persistently")


@dataclass(frozen=True)
class Analysis:
    scenario: str
    elastic_frequency: float
    bandwidth: tuple  #: of Check
    step: StepStability
    lyapunov: Lyapunov
    bounds: UltimateBounds
    excitation: Excitation
    warnings: tuple  #: (key, message)
    result: Result = field(repr=False)
    margins: dict = field(default_factory=dict)  #: linear.loop_margins: "continuous" and, when sampled, "sampled"
    margins_reason: str = ""  #: why there are no margins (the loop cannot be linearised), else ""

    @property
    def torque_error(self) -> np.ndarray:
        """ε_τ(t) = τ_s − τ_s,d [N·m] (trace columns elastic_torque and desired_torque)."""
        return self.result.elastic_torque - self.result.desired_torque

    def check(self, name: str) -> Check:
        for c in self.bandwidth:
            if c.name == name:
                return c
        raise KeyError(name)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: arrays are left out, complex numbers are [re, im], non-finite numbers None."""

        def clean(v):
            if isinstance(v, np.ndarray):
                return None
            if isinstance(v, complex):
                return [_f(v.real), _f(v.imag)]
            if isinstance(v, (float, np.floating)):
                return _f(v)
            if isinstance(v, (np.bool_,)):
                return bool(v)
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items() if not isinstance(x, np.ndarray)}
            return v

        out = {"scenario": self.scenario, "elastic_frequency": self.elastic_frequency,
               "bandwidth": [asdict(c) for c in self.bandwidth]}
        for part in ("step", "lyapunov", "bounds", "excitation"):
            obj = getattr(self, part)
            out[part] = {k: getattr(obj, k) for k in obj.__dataclass_fields__}
        out["step"]["stable"] = self.step.stable
        out["warnings"] = [{"key": k, "message": m} for k, m in self.warnings]
        out["margins"] = {k: dict(m) for k, m in self.margins.items()}
        out["margins_reason"] = self.margins_reason or None
        return clean(out)

    def report(self) -> str:
        """The text report."""
        b, st, ly, ex = self.bounds, self.step, self.lyapunov, self.excitation
        lines = [f"analysis of {self.scenario}",
                 f"elastic frequency  omega_e = sqrt(K (1/J_m + 1/J_l)) = {self.elastic_frequency:.4g} rad/s", "",
                 "bandwidth separation"]
        for c in self.bandwidth:
            lines.append(f"  [{c.verdict:8s}] {c.name}: {c.detail} (needs {c.requirement})")
            if c.change:
                lines.append(f"             change: {c.change}")
        lines += ["", f"step-size stability ({st.loop}, estimates frozen, {st.points} points)",
                  f"  eigenvalues at t = 0: " + ", ".join(_fmt_c(z) for z in st.eigenvalues_initial),
                  f"  largest stable RK4 step: {st.dt_max:.4g} s (at t = 0: {st.dt_max_initial:.4g} s; limited by "
                  f"lambda = {_fmt_c(st.limiting_eigenvalue)} at t = {st.limiting_time:.4g} s)",
                  f"  dt = {st.dt:.4g} s: max |R(lambda dt)| = {st.amplification:.6f} -> "
                  f"{'stable' if st.stable else 'UNSTABLE'}",
                  f"  frozen loop along the run: max Re lambda = {st.max_real_part:.4g} 1/s, "
                  f"least damping ratio {st.min_damping:.3g}", "",
                  "Lyapunov function V = J_l s^2/2 + J~^2/(2 gamma_J) + b~^2/(2 gamma_b)"]
        if ly.applicable:
            lines += [f"  V(0) = {ly.V0:.6g}, V(T) = {ly.V_final:.6g}",
                      f"  identity dV/dt = -(k_s + b_l) s^2 + s eps_tau: max residual {ly.max_residual:.3g} "
                      f"(max |dV/dt| {ly.max_Vdot:.3g}); with link torques and projection term {ly.max_residual_full:.3g}"]
        else:
            lines.append(f"  not checked: {ly.reason}")
        lines += ["", f"ultimate bounds (Problem 3), c = k_s + b_l = {b.c:.4g}, after t0 = {b.t0:g} s",
                  f"  eps_bar = max|eps_tau| = {b.eps_bar:.4g} (whole run), {b.eps_bar_t0:.4g} (t >= t0)",
                  f"  lesson's radius eps_bar/c = {b.lesson_radius:.4g} vs max|s| = {b.max_s_t0:.4g} -> "
                  f"{'holds' if b.lesson_holds else f'VIOLATED on {100 * b.lesson_violation_fraction:.1f}% of samples'}",
                  f"  mean square (1/T) int s^2 = {b.mean_square:.4g} <= 2V(0)/(cT) + eps_bar^2/c^2 = {b.mean_square_bound:.4g} "
                  f"-> {'holds' if b.mean_square_holds else 'VIOLATED'} (with int eps^2: {b.mean_square_bound_l2:.4g})",
                  f"  pointwise with parameter error: sup|J~ q_r'' + b~ q_r' + eps_tau|/c = {b.pointwise_radius:.4g} "
                  f"-> {'holds' if b.pointwise_holds else 'VIOLATED'}; a priori from the bounds box {b.a_priori_radius:.4g} "
                  f"-> {'holds' if b.a_priori_holds else 'VIOLATED'}",
                  f"  the dropped term sup|J~ q_r'' + b~ q_r'| = {b.parameter_term_t0:.4g}", "",
                  f"excitation (Problem 4), window W = {ex.window:.4g} s",
                  f"  lambda_min of the Gram matrix of [q_r'', q_r']: {ex.lambda_min_run:.4g} (run, t >= t0 + W), "
                  f"{ex.lambda_min_closed_form:.4g} (closed form), {ex.lambda_min_long_window:.4g} (long window)",
                  f"  ideal-loop convergence time constants: " + ", ".join(_fmt_tc(x) for x in ex.time_constants),
                  f"  verdict: {ex.verdict}", ""]
        lines += margins_lines(self.result.scenario, self.margins, self.margins_reason)
        if self.warnings:
            lines += ["", "warnings"] + [f"  {k}: {m}" for k, m in self.warnings]
        return "\n".join(lines) + "\n"

    def plot(self, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
        """Write analysis_lyapunov.png, analysis_bounds.png, analysis_excitation.png, analysis_step.png."""
        return save_plots(self, out_dir)


def loop_margins(sc: Scenario) -> tuple[dict, str]:
    """(linear.loop_margins of the scenario, "") or ({}, why not) when its loop cannot be linearised."""
    from .linear import loop_margins as lm

    try:
        return lm(sc), ""
    except ScenarioError as e:
        return {}, str(e)


def margin_label(sc: Scenario, name: str) -> str:
    """What a margins entry describes: the continuous loop, or the sampled one with its period and delay."""
    if name == "sampled":
        from .linear import _sample

        T, d = _sample(sc)
        return f"sampled (T = {T:g} s, {d} sample(s) of delay; as run)"
    return "continuous" + (" (the same gains without sampling)" if sc.sampled else "")


def margins_lines(sc: Scenario, margins: Mapping[str, Any], reason: str) -> list[str]:
    """The text report's lines for the loop margins (the numbers as Margins.report prints them)."""
    lines = ["loop margins (loop gain broken at the plant input, at the initial state and estimates; "
             "flexarm.linear.margins)"]
    if not margins:
        return lines + [f"  not linearised: {reason}"]
    return lines + [f"  {margin_label(sc, k)}: {m.report()}" for k, m in margins.items()]


def _fmt_c(z: complex) -> str:
    z = complex(z)
    return f"{z.real:.4g}" if abs(z.imag) < 1e-9 * max(1.0, abs(z)) else f"{z.real:.4g}{z.imag:+.4g}j"


def _fmt_tc(x: float) -> str:
    return "inf" if not math.isfinite(x) else f"{x:.4g} s"


# --------------------------------------------------------------------------------------------
# The analyses
# --------------------------------------------------------------------------------------------

def _step_stability(result: Result, points: int) -> StepStability:
    sc = result.scenario
    d = sc.to_dict()
    n = len(result)
    idx = np.unique(np.linspace(0, n - 1, max(2, points)).round().astype(int))
    sampled = sc.sampled
    times, dtmax, maxre = [], [], []
    worst = (math.inf, 0.0, 0j)
    amp = 0.0
    min_damp = math.inf  # stays inf when no mode oscillates
    ev0 = None
    for k in idx:
        x = [result.q[k], result.q_dot[k], result.theta[k], result.theta_dot[k], result.J_hat[k], result.b_hat[k]]
        if not all(math.isfinite(v) for v in x):
            break
        A = plant_jacobian(sc, x) if sampled else closed_loop_jacobian(d, float(result.t[k]), x)
        ev = np.linalg.eigvals(A)
        if ev0 is None:
            ev0 = ev
        # a mode unstable in continuous time (Re λ > 0) is the loop's fault, not the step's: the frozen-loop
        # check reports it, the step limit is taken over the other modes
        limits = [rk4_step_limit(z) if z.real <= 1e-12 * abs(z) else math.inf for z in ev]
        j = int(np.argmin(limits))
        if limits[j] < worst[0]:
            worst = (limits[j], float(result.t[k]), complex(ev[j]))
        damped = ev[ev.real <= 1e-12 * np.abs(ev)]
        if len(damped):
            amp = max(amp, float(np.max(np.abs(rk4_amplification(damped * sc.sim.dt)))))
        osc = ev[np.abs(ev.imag) > 1e-9 * np.maximum(1.0, np.abs(ev))]
        if len(osc):
            min_damp = min(min_damp, float(np.min(-osc.real / np.abs(osc))))
        times.append(float(result.t[k]))
        dtmax.append(min(limits))
        maxre.append(float(ev.real.max()))
    return StepStability(
        dt=sc.sim.dt, loop="plant alone (sampled control)" if sampled else "closed loop (continuous control)",
        eigenvalues_initial=tuple(complex(z) for z in sorted(ev0, key=lambda z: (z.real, z.imag))),
        dt_max_initial=min([rk4_step_limit(z) for z in ev0 if z.real <= 1e-12 * abs(z)] or [math.inf]), dt_max=worst[0], limiting_time=worst[1],
        limiting_eigenvalue=worst[2], amplification=amp, max_real_part=max(maxre), min_damping=min_damp,
        points=len(times), times=np.array(times), dt_max_along=np.array(dtmax), max_real_along=np.array(maxre))


def _link_torques(result: Result) -> np.ndarray:
    """δ_ℓ: what acts on the link besides τ_s and −b_ℓq̇ (disturbance, Coulomb friction) [N·m]."""
    p = result.scenario.plant
    delta = np.zeros_like(result.t)
    if "d_link" in result.columns:
        delta = delta + result.d_link
    if p.link_coulomb:
        delta = delta - p.link_coulomb * np.tanh(result.q_dot / p.coulomb_velocity)
    return delta


def _lyapunov(result: Result, V: np.ndarray, s: np.ndarray, eps: np.ndarray, q_ddot_r, q_dot_r) -> Lyapunov:
    sc = result.scenario
    p, g = sc.plant, sc.adaptation
    t = result.t
    c = sc.controller.k_s + p.link_damping
    if sc.sampled:
        return Lyapunov(False, "sampled control: the estimates change once per sample and tau_s,d is held, "
                        "so V is not differentiable along the run", float(V[0]), float(V[-1]), math.nan, math.nan,
                        math.nan, math.nan, t, V, np.full_like(t, np.nan), np.full_like(t, np.nan),
                        np.full_like(t, np.nan))
    Vdot = np.gradient(V, t)
    identity = -c * s * s + s * eps
    Jt, bt = result.J_hat - p.link_inertia, result.b_hat - p.link_damping
    # the adaptation law's deviation from −Γφs: projection, leakage, freezing
    law = (Jt * (np.gradient(result.J_hat, t) + g.gamma_J * q_ddot_r * s) / g.gamma_J
           + bt * (np.gradient(result.b_hat, t) + g.gamma_b * q_dot_r * s) / g.gamma_b)
    extra = s * _link_torques(result) + law
    inner = slice(1, -1)  # np.gradient is one-sided at the ends
    res = np.abs(Vdot - identity)[inner]
    res_full = np.abs(Vdot - identity - extra)[inner]
    integ = V - V[0] - _cumtrapz(identity + extra, t)
    return Lyapunov(True, "", float(V[0]), float(V[-1]), float(res.max()), float(res_full.max()),
                    float(np.abs(Vdot[inner]).max()), float(np.abs(integ).max() / max(np.abs(V).max(), 1e-300)),
                    t, V, Vdot, identity, extra)


def _bounds(result: Result, V: np.ndarray, s: np.ndarray, eps: np.ndarray, q_ddot_r, q_dot_r, t0: float) -> UltimateBounds:
    sc = result.scenario
    p, g = sc.plant, sc.adaptation
    t = result.t
    c = sc.controller.k_s + p.link_damping
    T = float(t[-1] - t[0])
    late = t >= t0
    eps_link = eps + _link_torques(result)
    eps_bar, eps_bar_t0 = float(np.abs(eps_link).max()), float(np.abs(eps_link[late]).max())
    max_s = float(np.abs(s[late]).max())
    r_lesson = eps_bar_t0 / c
    ms = _trapz(s * s, t) / T
    ms_bound = 2 * V[0] / (c * T) + np.float64(eps_bar) ** 2 / c**2
    ms_l2 = (2 * V[0] / c + _trapz(eps_link**2, t) / c**2) / T
    Jt, bt = result.J_hat - p.link_inertia, result.b_hat - p.link_damping
    param = Jt * q_ddot_r + bt * q_dot_r
    w = param + eps_link
    # |s(t)| <= |s(t0)| e^(−c(t−t0)/J_l) + max_{[t0,t]} |w| / c (comparison lemma on J_l s' = −c s + w)
    tl, sl, wl = t[late], s[late], np.abs(w[late])
    envelope = abs(sl[0]) * np.exp(-c * (tl - tl[0]) / p.link_inertia) + np.maximum.accumulate(wl) / c
    tol = 1e-9 * max(1.0, float(np.abs(sl).max()))
    J_box = max(abs(g.J_bounds[0] - p.link_inertia), abs(g.J_bounds[1] - p.link_inertia))
    b_box = max(abs(g.b_bounds[0] - p.link_damping), abs(g.b_bounds[1] - p.link_damping))
    a_priori = (eps_bar_t0 + J_box * np.abs(q_ddot_r[late]).max() + b_box * np.abs(q_dot_r[late]).max()) / c
    a_priori_env = abs(sl[0]) * np.exp(-c * (tl - tl[0]) / p.link_inertia) + a_priori
    return UltimateBounds(
        t0=t0, c=c, eps_bar=eps_bar, eps_bar_t0=eps_bar_t0, max_s_t0=max_s, lesson_radius=r_lesson,
        lesson_holds=bool(max_s <= r_lesson), lesson_violation_fraction=float(np.mean(np.abs(sl) > r_lesson)),
        mean_square=ms, mean_square_bound=float(ms_bound), mean_square_bound_l2=float(ms_l2),
        mean_square_holds=bool(ms <= ms_bound), pointwise_radius=float(wl.max() / c),
        pointwise_holds=bool(np.all(np.abs(sl) <= envelope + tol)), a_priori_radius=float(a_priori),
        a_priori_holds=bool(np.all(np.abs(sl) <= a_priori_env + tol)), parameter_term_t0=float(np.abs(param[late]).max()))


def default_window(scenario: Scenario) -> float:
    """The longest period of the reference's sines (5 s without any), at most half the horizon."""
    ws = [w for _, w, _ in _sines(scenario)]
    W = 2 * math.pi / min(ws) if ws else 5.0
    return min(W, 0.5 * scenario.sim.t_final)


def _excitation(result: Result, q_ddot_r, q_dot_r, t0: float, window: float | None) -> Excitation:
    sc = result.scenario
    t = result.t
    W = default_window(sc) if window is None else float(window)
    start = min(t0 + W, float(t[-1]))
    at = np.linspace(max(W, t[0] + W), float(t[-1]), 400)
    G_run = gram_windowed(t, q_ddot_r, q_dot_r, W, at)
    G_cf = gram_closed_form(sc, at, W)
    _, qd_dot, qd_ddot = reference_derivatives(sc, t)
    G_num = gram_windowed(t, qd_ddot, qd_dot, W, at)
    G_inf = gram_closed_form(sc, 0.0, None)[0]
    lam_run, lam_cf = _lambda_min(G_run), _lambda_min(G_cf)
    late = at >= start - 1e-12
    scale = float(np.linalg.eigvalsh(G_inf).max())
    lam_inf = float(np.linalg.eigvalsh(G_inf).min())
    Gam = np.diag([math.sqrt(sc.adaptation.gamma_J), math.sqrt(sc.adaptation.gamma_b)])
    c = sc.controller.k_s + sc.plant.link_damping
    rates = np.linalg.eigvalsh(Gam @ G_inf @ Gam) / c
    tcs = tuple(sorted(1.0 / r if r > 0 else math.inf for r in rates))
    lam_run_min = float(lam_run[late].min()) if late.any() else math.nan
    tiny = 1e-9 * max(scale, 1e-300)
    if scale == 0.0 or lam_inf <= tiny:
        verdict = ("not exciting: the Gram matrix of [q_r'', q_r'] loses rank (lambda_min -> 0), so tracking "
                   "can succeed while J_hat and b_hat stop wherever they are")
    else:
        verdict = (f"persistently exciting: lambda_min(G) >= {lam_run_min:.3g} over every window; in the ideal loop "
                   f"(eps_tau = 0) the estimates converge with time constants {', '.join(_fmt_tc(x) for x in tcs)}"
                   f" against a horizon of {sc.sim.t_final:g} s; a torque error eps_tau correlated with phi biases "
                   f"the limit")
    return Excitation(
        window=W, lambda_min_run=lam_run_min, lambda_min_closed_form=float(lam_cf[late].min()) if late.any() else math.nan,
        lambda_min_long_window=lam_inf, closed_form_error=float(np.abs(G_num - G_cf).max()),
        run_vs_closed_form=float(np.abs(lam_run - lam_cf)[late].max() / scale) if late.any() and scale > 0 else math.nan,
        time_constants=tcs, verdict=verdict, t=at, lambda_min=lam_run, lambda_min_reference=lam_cf)


def _outer_change(we: float, lam: float, k_s: float, p) -> str:
    parts = []
    k_max = we / SEPARATION_OK * p.link_inertia - p.link_damping
    if k_s > k_max:
        parts.append(f"lower controller.k_s to <= {max(k_max, 0.0):.3g}")
    if lam > we / SEPARATION_OK:
        parts.append(f"lower controller.lambda to <= {we / SEPARATION_OK:.3g}")
    need = (SEPARATION_OK * (k_s + p.link_damping) / p.link_inertia) ** 2
    parts.append(f"or raise omega_e (plant.stiffness to >= {need / (1 / p.motor_inertia + 1 / p.link_inertia):.3g} "
                 f"at this motor inertia; omega_e^2 = K (1/J_m + 1/J_l))")
    return ", ".join(parts)


def _bandwidth(sc: Scenario, result: Result, step: StepStability, q_ddot_r, q_dot_r) -> tuple:
    p, c, g = sc.plant, sc.controller, sc.adaptation
    we = elastic_frequency(p.link_inertia, p.motor_inertia, p.stiffness)
    dt = sc.sim.dt
    checks = []
    dt_res = 2 * math.pi / (STEPS_PER_ELASTIC_PERIOD * we)
    ok = dt <= dt_res
    checks.append(Check("integration step resolves omega_e", "sim.dt", 2 * math.pi / (we * dt),
                        f">= {STEPS_PER_ELASTIC_PERIOD} steps per elastic period",
                        "ok" if ok else "fail", f"{2 * math.pi / (we * dt):.4g} steps per elastic period",
                        "" if ok else f"set sim.dt <= {dt_res:.3g} s"))
    ok = step.stable
    checks.append(Check("integration step inside the RK4 stability region", "sim.dt", step.dt_max,
                        "|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1 for every z = lambda dt", "ok" if ok else "fail",
                        f"dt = {dt:.4g} s, largest stable {step.dt_max:.4g} s (lambda = {_fmt_c(step.limiting_eigenvalue)})",
                        "" if ok else f"set sim.dt <= {0.9 * step.dt_max:.3g} s (a 10% margin), or lower the motor-servo "
                                      "gains that create the fast eigenvalue"))
    if sc.sampled:
        T = sc.controller.sample_period
        n = 2 * math.pi / (we * T)
        ok = n >= SAMPLES_PER_ELASTIC_PERIOD
        checks.append(Check("controller sample rate resolves omega_e", "controller.sample_period", n,
                            f">= {SAMPLES_PER_ELASTIC_PERIOD} samples per elastic period", "ok" if ok else "fail",
                            f"{n:.4g} samples per elastic period (T = {T:.4g} s)",
                            "" if ok else f"set controller.sample_period <= {2 * math.pi / (SAMPLES_PER_ELASTIC_PERIOD * we):.3g} s"))
    else:
        checks.append(Check("controller sample rate resolves omega_e", "controller.sample_period", math.inf,
                            f">= {SAMPLES_PER_ELASTIC_PERIOD} samples per elastic period", "n/a",
                            "continuous control (sample_period = 0)"))
    w_s = (c.k_s + p.link_damping) / p.link_inertia
    lam = c.lambda_
    w_o = max(lam, w_s)
    ratio = we / w_o

    def grade(x):
        return "ok" if x >= SEPARATION_OK else ("marginal" if x >= SEPARATION_MARGINAL else "fail")

    v = grade(ratio)
    checks.append(Check("outer loop slower than the elastic mode", "controller.k_s", ratio,
                        f"omega_e / max(lambda, (k_s + b_l)/J_l) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)",
                        v, f"outer-loop rate {w_o:.4g} rad/s (lambda {lam:g}, (k_s + b_l)/J_l {w_s:.4g}) against "
                           f"omega_e {we:.4g} rad/s: ratio {ratio:.3g}",
                        "" if v == "ok" else _outer_change(we, lam, c.k_s, p)))
    w_m = math.sqrt(c.k_pm / p.motor_inertia)
    zeta_m = (c.k_dm + p.motor_damping) / (2 * math.sqrt(c.k_pm * p.motor_inertia))
    ratio_m = w_m / w_o
    v = grade(ratio_m)
    checks.append(Check("motor servo faster than the outer loop", "controller.k_pm", ratio_m,
                        f"sqrt(k_pm/J_m) / outer-loop rate >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)", v,
                        f"servo {w_m:.4g} rad/s (damping ratio (k_dm + b_m)/(2 sqrt(k_pm J_m)) = {zeta_m:.3g}) against "
                        f"{w_o:.4g} rad/s: ratio {ratio_m:.3g}",
                        "" if v == "ok" else f"raise controller.k_pm towards {(SEPARATION_OK * w_o) ** 2 * p.motor_inertia:.4g} "
                                             f"with controller.k_dm for damping (check the RK4 step again), or slow the outer loop"))
    if step.max_real_part >= 0:
        v, change = "fail", ("the frozen loop is unstable: raise controller.k_dm (servo damping), lower controller.k_pm "
                             "or the outer-loop gains, or tighten adaptation.J_bounds so J_hat cannot reach it")
    elif step.min_damping < DAMPING_MARGINAL:
        v, change = "marginal", "raise controller.k_dm for servo damping, or slow the outer loop"
    else:
        v, change = "ok", ""
    if sc.sampled:
        v, change = "n/a", ""
    checks.append(Check("frozen closed loop stable and damped along the run", "controller.k_dm", step.min_damping,
                        f"max Re lambda < 0 and least damping ratio >= {DAMPING_MARGINAL:g}", v,
                        "sampled control (not linearised)" if sc.sampled else
                        f"max Re lambda {step.max_real_part:.4g} 1/s, least damping ratio {step.min_damping:.3g}", change))
    gphi = g.gamma_J * q_ddot_r**2 + g.gamma_b * q_dot_r**2
    finite = np.isfinite(gphi)
    w_a = math.sqrt(float(gphi[finite].max()) / p.link_inertia) if finite.any() else math.nan
    ratio_a = w_s / w_a if w_a > 0 else math.inf
    v = grade(ratio_a) if math.isfinite(w_a) else "fail"
    scale = (ratio_a / SEPARATION_OK) ** 2 if math.isfinite(ratio_a) else 0.0
    checks.append(Check("adaptation slower than the outer loop", "adaptation.gamma_J", ratio_a,
                        f"(k_s + b_l)/J_l / sqrt(max phi' Gamma phi / J_l) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)",
                        v, f"adaptation rate {w_a:.4g} rad/s (peak over the run) against (k_s + b_l)/J_l = {w_s:.4g} rad/s "
                           f"and omega_e = {we:.4g} rad/s: ratio {ratio_a:.3g}",
                        "" if v == "ok" else f"scale adaptation.gamma_J and gamma_b by <= {scale:.3g}"))
    return we, tuple(checks)


def _warnings(sc: Scenario, step: StepStability, result: Result) -> list[tuple[str, str]]:
    p, g = sc.plant, sc.adaptation
    out: list[tuple[str, str]] = []
    if sc.controller.inner_loop == "backstepping":
        out.append(("controller.inner_loop", "backstepping: the servo, step-size and frozen-loop checks describe the "
                    "lesson's servo loop with these gains, not this one (its proof: docs/analysis.md)"))
        out.append(("controller.inner_loop", "backstepping: the estimates are not projected, so the bounds of "
                    "Problem 3 that use the projection box do not apply"))
    if not (g.J_bounds[0] <= p.link_inertia <= g.J_bounds[1]):
        out.append(("adaptation.J_bounds", f"[{g.J_bounds[0]:g}, {g.J_bounds[1]:g}] excludes the true J_l = "
                    f"{p.link_inertia:g}: projection no longer keeps dV/dt <= -(k_s + b_l) s^2 + s eps_tau, and the "
                    "bounds of Problem 3 do not apply"))
    if not (g.b_bounds[0] <= p.link_damping <= g.b_bounds[1]):
        out.append(("adaptation.b_bounds", f"[{g.b_bounds[0]:g}, {g.b_bounds[1]:g}] excludes the true b_l = "
                    f"{p.link_damping:g}: projection no longer keeps dV/dt <= -(k_s + b_l) s^2 + s eps_tau, and the "
                    "bounds of Problem 3 do not apply"))
    if not step.stable:
        out.append(("sim.dt", f"dt = {sc.sim.dt:g} s is outside the RK4 stability region of the linearised loop "
                    f"(largest stable step {step.dt_max:.4g} s); the run is a numerical artefact"))
    if step.max_real_part >= 0 and not sc.sampled:
        out.append(("controller", f"the closed loop with the estimates frozen is unstable along the run "
                    f"(max Re lambda = {step.max_real_part:.4g} 1/s)"))
    for k, m in result.summary.warnings:
        out.append((k, m))
    if result.summary.status != "ok":
        out.append(("status", f"the run stopped: {result.summary.status} {result.summary.reason}".strip()))
    return out


def _supported(sc: Scenario) -> Scenario:
    """The analyses are of the one-joint loop and of the flexible link: an arm is refused, naming its kind."""
    if sc.plant.kind == "flexible_joint":
        raise ScenarioError("plant.kind", "analyze reads one-joint runs (flexible_joint_1) and flexible links "
                                          "(flexible_link); an n-joint arm (flexible_joint) is not supported: its "
                                          "figures are in summary.json and its plots in the run folder")
    return sc


def _as_result(source: Any, overrides: Mapping[str, Any] | None, scenario: Any = None) -> Result:
    """The run to analyse. The analyses differentiate the trace, so they need every sample: a
    scenario is simulated with sim.record_every = 1, and a thinned Result is refused. A run folder
    (any CLI's trace.csv and summary.json) is read back and checked against its scenario."""
    every = {"sim.record_every": 1}
    if isinstance(source, (str, pathlib.Path)) and pathlib.Path(source).is_dir():
        if overrides:
            raise ScenarioError("--set", "applies to a scenario, not to a run folder (pass the run's scenario with --scenario)")
        return _from_run_folder(pathlib.Path(source), scenario)
    if scenario is not None:
        raise ScenarioError("--scenario", "is for run folders; give the scenario itself as the source")
    if isinstance(source, Result):
        _supported(source.scenario)
        if overrides:
            return simulate(source.scenario.with_overrides({**dict(overrides), **every}))
        if source.scenario.sim.record_every != 1:
            raise ScenarioError("sim.record_every", "analyze needs every sample of the run (got a trace that keeps "
                                f"every {source.scenario.sim.record_every}th); simulate it with sim.record_every = 1")
        return source
    if isinstance(source, Scenario):
        return simulate(_supported(source.with_overrides({**dict(overrides or {}), **every})))
    return simulate(_supported(load_scenario(source, {**dict(overrides or {}), **every})))


def _from_run_folder(folder: pathlib.Path, scenario: Any) -> Result:
    from .rundir import RunFolderError, read_run

    result, _, source = read_run(folder, scenario)
    sc = _supported(result.scenario)
    if sc.sim.record_every != 1:
        raise RunFolderError(str(folder), "its trace keeps every "
                             f"{sc.sim.record_every}th sample; analyze needs every sample (sim.record_every = 1)")
    need = ("t", "q", "q_dot", "theta", "theta_dot", "J_hat", "b_hat", "error", "elastic_torque", "desired_torque")
    if sc.plant.kind == "flexible_link":  # the link's analyses read the hub's columns
        need = ("t", "q", "J_hat", "b_hat", "error")
    missing = [c for c in need if c not in result.columns]
    if missing:
        raise RunFolderError(str(folder / "trace.csv"), f"lacks the columns {', '.join(missing)}")
    # The trace must be the scenario's run: the same samples, within the five implementations' agreement.
    ref = simulate(sc)
    n = min(len(ref), len(result))
    for c in [c for c in ("q", "theta", "J_hat", "b_hat") if c in ref.columns]:
        d = float(np.max(np.abs(result.columns[c][:n] - ref.columns[c][:n]))) if n else 0.0
        if not d <= 1e-9:
            raise RunFolderError(str(folder), f"its trace is not the run of the scenario ({source}): {c} differs by "
                                 f"{d:.3g}; pass the run's scenario with --scenario")
    return result


def analyze(source: Result | Scenario | str | pathlib.Path | Mapping[str, Any] | None = None, *,
            overrides: Mapping[str, Any] | None = None, t0: float = 2.0, window: float | None = None,
            points: int = 41, scenario: Any = None) -> Analysis:
    """Analyse a run (a :class:`Result`, or a run folder any flexarm CLI wrote) or simulate a scenario
    first (a Scenario, name, file, mapping, None).

    ``scenario``: for a run folder without a scenario file, the scenario it was run from (default:
    the built-in scenario its summary names);

    ``t0``: the transient skipped by the pointwise radii and the excitation verdict [s];
    ``window``: the Gram-matrix window W [s] (default: the reference's longest period);
    ``points``: how many samples along the run are linearised for the step-size check.
    """
    # before anything runs or is read
    if not isinstance(points, int) or isinstance(points, bool) or points < 1:
        raise ScenarioError("points", f"must be an integer >= 1 (got {points})")
    if points > MAX_POINTS:
        raise ScenarioError("points", f"must be at most {MAX_POINTS:,} (each point is one linearisation; got {points:,})")
    result = _as_result(source, overrides, scenario)
    sc = result.scenario
    if sc.plant.kind == "flexible_link":  # the link's own analyses (flexarm.link); t0 and window are the joint's
        from .link import analyze_link

        with np.errstate(all="ignore"):
            return analyze_link(result)
    if not (isinstance(t0, (int, float)) and math.isfinite(t0) and 0 <= t0 < sc.sim.t_final):
        raise ScenarioError("t0", f"must be in [0, t_final = {sc.sim.t_final:g}) (got {t0})")
    if window is not None and not (isinstance(window, (int, float)) and 0 < window <= sc.sim.t_final):
        raise ScenarioError("window", f"must be in (0, t_final = {sc.sim.t_final:g}] (got {window})")
    if len(result) < 3:
        raise ScenarioError("sim.t_final", "the run has fewer than 3 samples")
    with np.errstate(all="ignore"):  # a diverged run's trace overflows; its figures become inf/nan
        return _analyze(result, float(t0), window, points)


def _analyze(result: Result, t0: float, window: float | None, points: int) -> Analysis:
    sc = result.scenario
    p, g = sc.plant, sc.adaptation
    q_ddot_r, q_dot_r, s = regressor(result)
    eps = result.elastic_torque - result.desired_torque
    Jt, bt = result.J_hat - p.link_inertia, result.b_hat - p.link_damping
    V = 0.5 * p.link_inertia * s * s + Jt * Jt / (2 * g.gamma_J) + bt * bt / (2 * g.gamma_b)
    step = _step_stability(result, points)
    we, checks = _bandwidth(sc, result, step, q_ddot_r, q_dot_r)
    mg, why = loop_margins(sc)
    return Analysis(margins=mg, margins_reason=why, scenario=sc.name, elastic_frequency=we, bandwidth=checks, step=step,
                    lyapunov=_lyapunov(result, V, s, eps, q_ddot_r, q_dot_r),
                    bounds=_bounds(result, V, s, eps, q_ddot_r, q_dot_r, t0),
                    excitation=_excitation(result, q_ddot_r, q_dot_r, t0, window),
                    warnings=tuple(_warnings(sc, step, result)), result=result)


# --------------------------------------------------------------------------------------------
# Plots
# --------------------------------------------------------------------------------------------

def _figures(a: Analysis) -> dict[str, Any]:
    from matplotlib.figure import Figure

    r, b, ly, ex, st = a.result, a.bounds, a.lyapunov, a.excitation, a.step
    figs = {}
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(ly.t, ly.V, label="V(t)")
    ax1.set_yscale("log")
    ax1.set_ylabel("V")
    ax1.set_title("Lyapunov function")
    if ly.applicable:
        ax2.plot(ly.t, ly.Vdot, label="dV/dt (from the trace)")
        ax2.plot(ly.t, ly.identity, "--", label=r"$-(k_s+b_\ell)s^2 + s\varepsilon_\tau$")
        ax2.set_ylim(np.percentile(ly.identity, 0.5) * 1.2, max(np.percentile(ly.identity, 99.5) * 1.2, 1e-12))
    ax2.set_ylabel("dV/dt")
    figs["analysis_lyapunov"] = fig
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(r.t, a.torque_error, lw=0.8)
    ax1.set_ylabel(r"$\varepsilon_\tau = \tau_s - \tau_{s,d}$ [N·m]")
    ax1.set_ylim(-3 * b.eps_bar_t0, 3 * b.eps_bar_t0)
    ax1.set_title("Torque-realisation error (clipped to 3 eps_bar after t0)")
    _, _, s = regressor(r)
    ax2.plot(r.t, np.abs(s), lw=0.8, label="|s|")
    ax2.axhline(b.lesson_radius, color="tab:red", ls="--", label=f"lesson radius {b.lesson_radius:.3g}")
    ax2.axhline(b.pointwise_radius, color="tab:green", ls="--", label=f"with parameter error {b.pointwise_radius:.3g}")
    ax2.axvline(b.t0, color="0.5", ls=":")
    ax2.set_ylim(0, 2 * max(b.max_s_t0, b.pointwise_radius))
    ax2.set_ylabel("|s| [rad/s]")
    ax2.set_title("Problem 3: ultimate bounds on |s|")
    figs["analysis_bounds"] = fig
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(ex.t, ex.lambda_min, label="run: [q_r'', q_r']")
    ax.plot(ex.t, ex.lambda_min_reference, "--", label="closed form: [q_d'', q_d']")
    ax.axhline(ex.lambda_min_long_window, color="0.5", ls=":", label="long-window limit")
    ax.set_ylabel(r"$\lambda_{min}$ of the windowed Gram matrix")
    ax.set_title(f"Excitation (W = {ex.window:.3g} s)")
    figs["analysis_excitation"] = fig
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.subplots()
    theta = np.linspace(0, 2 * np.pi, 721)
    rr = np.array([rk4_step_limit(complex(np.cos(x), np.sin(x))) if np.cos(x) <= 0 else np.nan for x in theta])
    ax.plot(rr * np.cos(theta), rr * np.sin(theta), color="0.3", label="RK4 stability boundary")
    z = np.array(st.eigenvalues_initial) * st.dt
    ax.plot(z.real, z.imag, "x", color="tab:red", label=f"lambda dt at t = 0 (dt = {st.dt:g} s)")
    ax.set_xlabel("Re z")
    ax.set_ylabel("Im z")
    ax.set_aspect("equal")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small")
    ax.set_title(f"Step-size stability: largest stable dt {st.dt_max:.3g} s")
    figs["analysis_step"] = fig
    for f in figs.values():
        for ax in f.axes:
            ax.grid(True, alpha=0.4)
            if ax.get_legend_handles_labels()[0] and ax.get_legend() is None:
                ax.legend(loc="best", fontsize="small")
        f.axes[-1].set_xlabel("time [s]" if f is not figs["analysis_step"] else "Re z")
    from .linear import linear_figure

    try:  # Bode, margins, poles and zeros (flexarm.linear); a loop linearize cannot read gets no figure
        figs["analysis_linear"] = linear_figure(r.scenario)
    except ScenarioError:
        pass
    return figs


def save_plots(a: Analysis, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write the analysis figures as PNG files into ``out_dir``; returns their paths."""
    from .io import atomic_write
    from .plots import png_writer

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for stem, fig in _figures(a).items():
        paths.append(atomic_write(out / f"{stem}.png", png_writer(fig, 100)))
    return paths


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message):  # usage errors exit 2, as everywhere in flexarm
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="flexarm analyze",
                 description="Analyse a scenario: bandwidth separation, RK4 step-size stability, Lyapunov identity, "
                             "the ultimate bounds of Problem 3, excitation (docs/analysis.md).")
    ap.add_argument("scenario", nargs="?", default=None,
                    help="built-in name, .toml/.json file, or a run folder (trace.csv or trace.parquet, and "
                         "summary.json) (default: benchmark)")
    ap.add_argument("--scenario", dest="run_scenario", default=None, metavar="SCENARIO",
                    help="for a run folder without a scenario file: the scenario it was run from")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scenario key, e.g. --set plant.stiffness=10 (repeatable)")
    ap.add_argument("--t0", type=float, default=2.0, help="transient skipped by the pointwise radii [s] (default 2)")
    ap.add_argument("--window", type=float, default=None, help="Gram-matrix window W [s]")
    ap.add_argument("--points", type=int, default=41, help="samples linearised for the step-size check")
    ap.add_argument("--out", type=pathlib.Path, default=None, help="write analysis.json, analysis.txt and plots here")
    ap.add_argument("--json", action="store_true", help="print the JSON instead of the text report")
    ap.add_argument("--locus", default=None, metavar="KEY",
                    help="with --out: also write analysis_locus.png, the frozen loop's root locus over KEY "
                         "(controller.k_s, k_pm, k_dm or lambda, 0.1 to 10 times its value)")
    return ap


def _locus(a: Any, key: str) -> Any:
    """The root-locus figure over ``key`` of the analysed run's frozen loop (flexarm.linear.locus_figure)."""
    from .linear import locus_figure

    return locus_figure(a.result.scenario, key)


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.locus is not None:  # checked before anything runs or is written
        from .linear import LOCUS_KEYS

        if args.locus not in LOCUS_KEYS:
            print(f"flexarm analyze: error: --locus: must be one of {', '.join(LOCUS_KEYS)} "
                  f"(got {args.locus!r})", file=sys.stderr)
            return 2
        if args.out is None:
            print("flexarm analyze: error: --locus: needs --out DIR (the figure is written there)", file=sys.stderr)
            return 2
    try:
        overrides = dict(parse_override(o) for o in args.overrides)
        a = analyze(args.scenario, overrides=overrides, t0=args.t0, window=args.window, points=args.points,
                    scenario=args.run_scenario)
        locus = None if args.locus is None else _locus(a, args.locus)  # refused (exit 2) before anything is written
    except ScenarioError as e:
        print(f"flexarm analyze: error: {e}", file=sys.stderr)
        return 2
    except (FileNotFoundError, KeyError, ValueError) as e:
        print(f"flexarm analyze: error: scenario: {e}", file=sys.stderr)
        return 2
    text = json.dumps(a.to_dict(), indent=2, allow_nan=False) + "\n" if args.json else a.report()
    if args.out is not None:
        from .io import atomic_write, atomic_write_text
        from .paths import PathError, check_output_file
        from .plots import png_writer

        try:  # an output that is a link, FIFO or device is refused (spec/CLI.md "Paths and names")
            for name in ("analysis.json", "analysis.txt"):
                check_output_file(args.out / name)
            args.out.mkdir(parents=True, exist_ok=True)
            atomic_write_text(args.out / "analysis.json", json.dumps(a.to_dict(), indent=2, allow_nan=False) + "\n")
            atomic_write_text(args.out / "analysis.txt", a.report())
            a.plot(args.out)
            if locus is not None:
                atomic_write(args.out / "analysis_locus.png", png_writer(locus, 100))
        except PathError as e:
            print(f"flexarm analyze: error: {e}", file=sys.stderr)
            return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
