"""The one-joint analyses (plant.kind = "flexible_joint_1"; docs/analysis.md): the result types and how
each part is computed from a run. flexarm.analysis is the façade that picks this or flexarm.link by the
plant's kind and re-exports these names.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .checks import Check, ChecksByName, json_ready
from .linear import margins_lines, margins_or_reason
from .numerics import (closed_loop_jacobian, cumtrapz, default_window, elastic_frequency, gram_closed_form,
                       gram_windowed, lambda_min, plant_jacobian, reference_derivatives, regressor, rk4_amplification,
                       rk4_step_limit, trapz)
from .scenario import Scenario
from .simulation import Result

__all__ = ["Analysis", "Check", "StepStability", "Lyapunov", "UltimateBounds", "Excitation", "analyze_joint",
           "STEPS_PER_ELASTIC_PERIOD", "SAMPLES_PER_ELASTIC_PERIOD", "SEPARATION_OK", "SEPARATION_MARGINAL",
           "DAMPING_MARGINAL"]

#: Steps per elastic period the integration step must give (the resolution rule dt <= 2π/(20 ω_e)).
STEPS_PER_ELASTIC_PERIOD = 20
#: Controller samples per elastic period below which the core warns (core/validate.hpp).
SAMPLES_PER_ELASTIC_PERIOD = 10
#: Separation factors: a fast loop should be this many times faster than the loop it serves.
SEPARATION_OK, SEPARATION_MARGINAL = 5.0, 2.0
#: Least damping ratio of the frozen closed loop below which the loop is called lightly damped.
DAMPING_MARGINAL = 0.1


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------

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
class Analysis(ChecksByName):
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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: arrays are left out, complex numbers are [re, im], non-finite numbers None."""

        out = {"scenario": self.scenario, "elastic_frequency": self.elastic_frequency,
               "bandwidth": [asdict(c) for c in self.bandwidth]}
        for part in ("step", "lyapunov", "bounds", "excitation"):
            obj = getattr(self, part)
            out[part] = {k: getattr(obj, k) for k in obj.__dataclass_fields__}
        out["step"]["stable"] = self.step.stable
        out["warnings"] = [{"key": k, "message": m} for k, m in self.warnings]
        out["margins"] = {k: dict(m) for k, m in self.margins.items()}
        out["margins_reason"] = self.margins_reason or None
        return json_ready(out)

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
        from .plots import save_analysis_plots  # matplotlib only when plotting

        return save_analysis_plots(self, out_dir)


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
    integ = V - V[0] - cumtrapz(identity + extra, t)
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
    ms = trapz(s * s, t) / T
    ms_bound = 2 * V[0] / (c * T) + np.float64(eps_bar) ** 2 / c**2
    ms_l2 = (2 * V[0] / c + trapz(eps_link**2, t) / c**2) / T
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
    lam_run, lam_cf = lambda_min(G_run), lambda_min(G_cf)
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


def _outer_change(we: float, lam: float, k_s: float, p, J_s: float, b_s: float) -> str:
    parts = []
    k_max = we / SEPARATION_OK * J_s - b_s
    if k_s > k_max:
        parts.append(f"lower controller.k_s to <= {max(k_max, 0.0):.3g}")
    if lam > we / SEPARATION_OK:
        parts.append(f"lower controller.lambda to <= {we / SEPARATION_OK:.3g}")
    need = (SEPARATION_OK * (k_s + b_s) / J_s) ** 2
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
    # The slow loop's inertia and damping: the link's for the two-loop law; link and motor together for
    # the composite law (its slow subsystem moves them as one body, docs/composite.md).
    composite = c.kind == "composite"
    J_s = p.link_inertia + p.motor_inertia if composite else p.link_inertia
    b_s = p.link_damping + p.motor_damping if composite else p.link_damping
    c_over_J = "(k_s + b_l + b_m)/(J_l + J_m)" if composite else "(k_s + b_l)/J_l"
    w_s = (c.k_s + b_s) / J_s
    lam = c.lambda_
    w_o = max(lam, w_s)
    ratio = we / w_o

    def grade(x):
        return "ok" if x >= SEPARATION_OK else ("marginal" if x >= SEPARATION_MARGINAL else "fail")

    v = grade(ratio)
    checks.append(Check("outer loop slower than the elastic mode", "controller.k_s", ratio,
                        f"omega_e / max(lambda, {c_over_J}) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)",
                        v, f"outer-loop rate {w_o:.4g} rad/s (lambda {lam:g}, {c_over_J} {w_s:.4g}) against "
                           f"omega_e {we:.4g} rad/s: ratio {ratio:.3g}",
                        "" if v == "ok" else _outer_change(we, lam, c.k_s, p, J_s, b_s)))
    if composite:
        checks.append(_fast_damping_check(sc, float(np.nanmax(result.J_hat))))
    else:
        checks.append(_servo_check(c, p, w_o, grade))
    checks.append(_frozen_loop_check(sc, step))
    checks.append(_adaptation_check(g, w_s, J_s, we, c_over_J, q_ddot_r, q_dot_r, grade))
    return we, tuple(checks)


def _servo_check(c, p, w_o: float, grade) -> Check:
    w_m = math.sqrt(c.k_pm / p.motor_inertia)
    zeta_m = (c.k_dm + p.motor_damping) / (2 * math.sqrt(c.k_pm * p.motor_inertia))
    ratio_m = w_m / w_o
    v = grade(ratio_m)
    return (Check("motor servo faster than the outer loop", "controller.k_pm", ratio_m,
                        f"sqrt(k_pm/J_m) / outer-loop rate >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)", v,
                        f"servo {w_m:.4g} rad/s (damping ratio (k_dm + b_m)/(2 sqrt(k_pm J_m)) = {zeta_m:.3g}) against "
                        f"{w_o:.4g} rad/s: ratio {ratio_m:.3g}",
                        "" if v == "ok" else f"raise controller.k_pm towards {(SEPARATION_OK * w_o) ** 2 * p.motor_inertia:.4g} "
                                             f"with controller.k_dm for damping (check the RK4 step again), or slow the outer loop"))


def composite_kv_min(sc: Scenario, J_hat: float) -> float:
    """k_v,min of the composite law at J_hat [N·m·s/rad]: the fast damping the elastic mode needs as K grows
    (docs/composite.md; the core's composite_kv_min)."""
    p, c = sc.plant, sc.controller
    J_l, J_m, b_l, b_m, D = p.link_inertia, p.motor_inertia, p.link_damping, p.motor_damping, p.joint_damping
    J = J_l + J_m
    return J_m * (c.k_s + J_hat * c.lambda_) / J - b_m * J_l / J - b_l * J_m * J_m / (J_l * J) - J_m * D * (1 / J_l + 1 / J_m)


def _fast_damping_check(sc: Scenario, J_hat_max: float) -> Check:
    k_v = sc.controller.k_v
    lo = composite_kv_min(sc, J_hat_max)
    ok = k_v >= lo
    return Check("fast damping above k_v,min", "controller.k_v", k_v / lo if lo > 0 else math.inf,
                 "k_v >= k_v,min = J_m (k_s + J_hat lambda)/J - b_m J_l/J - b_l J_m^2/(J_l J) - J_m D (1/J_l + 1/J_m), "
                 "J = J_l + J_m, at the run's largest J_hat (the elastic mode damped as K grows)", "ok" if ok else "fail",
                 f"k_v = {k_v:.4g} N·m·s/rad, k_v,min = {lo:.4g} N·m·s/rad at J_hat = {J_hat_max:.4g} kg·m²",
                 "" if ok else f"raise controller.k_v above {lo:.4g} (the frozen-loop check shows the margin)")


def _frozen_loop_check(sc: Scenario, step: StepStability) -> Check:
    composite = sc.controller.kind == "composite"
    key = "controller.k_v" if composite else "controller.k_dm"
    damping = "controller.k_v (fast damping)" if composite else "controller.k_dm (servo damping)"
    if step.max_real_part >= 0:
        v, change = "fail", (f"the frozen loop is unstable: raise {damping}, "
                             + ("lower the outer-loop gains" if composite else "lower controller.k_pm or the outer-loop gains")
                             + ", or tighten adaptation.J_bounds so J_hat cannot reach it")
    elif step.min_damping < DAMPING_MARGINAL:
        v, change = "marginal", f"raise {damping}, or slow the outer loop"
    else:
        v, change = "ok", ""
    if sc.sampled:
        v, change = "n/a", ""
    return Check("frozen closed loop stable and damped along the run", key, step.min_damping,
                 f"max Re lambda < 0 and least damping ratio >= {DAMPING_MARGINAL:g}", v,
                 "sampled control (not linearised)" if sc.sampled else
                 f"max Re lambda {step.max_real_part:.4g} 1/s, least damping ratio {step.min_damping:.3g}", change)


def _adaptation_check(g, w_s: float, J_s: float, we: float, c_over_J: str, q_ddot_r, q_dot_r, grade) -> Check:
    gphi = g.gamma_J * q_ddot_r**2 + g.gamma_b * q_dot_r**2
    finite = np.isfinite(gphi)
    w_a = math.sqrt(float(gphi[finite].max()) / J_s) if finite.any() else math.nan
    ratio_a = w_s / w_a if w_a > 0 else math.inf
    v = grade(ratio_a) if math.isfinite(w_a) else "fail"
    scale = (ratio_a / SEPARATION_OK) ** 2 if math.isfinite(ratio_a) else 0.0
    J_name = "(J_l + J_m)" if "J_m" in c_over_J else "J_l"
    return Check("adaptation slower than the outer loop", "adaptation.gamma_J", ratio_a,
                 f"{c_over_J} / sqrt(max phi' Gamma phi / {J_name}) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)",
                 v, f"adaptation rate {w_a:.4g} rad/s (peak over the run) against {c_over_J} = {w_s:.4g} rad/s "
                    f"and omega_e = {we:.4g} rad/s: ratio {ratio_a:.3g}",
                 "" if v == "ok" else f"scale adaptation.gamma_J and gamma_b by <= {scale:.3g}")


def _warnings(sc: Scenario, step: StepStability, result: Result) -> list[tuple[str, str]]:
    p, g = sc.plant, sc.adaptation
    out: list[tuple[str, str]] = []
    if sc.controller.inner_loop == "backstepping":
        out.append(("controller.inner_loop", "backstepping: the servo, step-size and frozen-loop checks describe the "
                    "lesson's servo loop with these gains, not this one (its proof: docs/analysis.md)"))
        out.append(("controller.inner_loop", "backstepping: the estimates are not projected, so the bounds of "
                    "Problem 3 that use the projection box do not apply"))
    if sc.controller.kind == "composite":
        out.append(("controller.kind", "composite: the separation checks use the slow subsystem's J_l + J_m and b_l + b_m "
                    "(what J_hat, b_hat estimate) and k_v against k_v,min; the Lyapunov function and the ultimate bounds "
                    "below are the lesson's two-loop ones, not this law's (docs/composite.md)"))
    # The estimates' true values: J_l, b_l for the two-loop law; J_l + J_m, b_l + b_m for the composite law.
    composite = sc.controller.kind == "composite"
    J_true = p.link_inertia + p.motor_inertia if composite else p.link_inertia
    b_true = p.link_damping + p.motor_damping if composite else p.link_damping
    J_name, b_name = ("J_l + J_m", "b_l + b_m") if composite else ("J_l", "b_l")
    if not (g.J_bounds[0] <= J_true <= g.J_bounds[1]):
        out.append(("adaptation.J_bounds", f"[{g.J_bounds[0]:g}, {g.J_bounds[1]:g}] excludes the true {J_name} = "
                    f"{J_true:g}: projection no longer keeps dV/dt <= -(k_s + b_l) s^2 + s eps_tau, and the "
                    "bounds of Problem 3 do not apply"))
    if not (g.b_bounds[0] <= b_true <= g.b_bounds[1]):
        out.append(("adaptation.b_bounds", f"[{g.b_bounds[0]:g}, {g.b_bounds[1]:g}] excludes the true {b_name} = "
                    f"{b_true:g}: projection no longer keeps dV/dt <= -(k_s + b_l) s^2 + s eps_tau, and the "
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


def analyze_joint(result: Result, t0: float, window: float | None, points: int) -> Analysis:
    """The analyses of a one-joint run (every sample recorded; the arguments checked by flexarm.analysis.analyze)."""
    sc = result.scenario
    p, g = sc.plant, sc.adaptation
    q_ddot_r, q_dot_r, s = regressor(result)
    eps = result.elastic_torque - result.desired_torque
    Jt, bt = result.J_hat - p.link_inertia, result.b_hat - p.link_damping
    V = 0.5 * p.link_inertia * s * s + Jt * Jt / (2 * g.gamma_J) + bt * bt / (2 * g.gamma_b)
    step = _step_stability(result, points)
    we, checks = _bandwidth(sc, result, step, q_ddot_r, q_dot_r)
    mg, why = margins_or_reason(sc)
    return Analysis(margins=mg, margins_reason=why, scenario=sc.name, elastic_frequency=we, bandwidth=checks, step=step,
                    lyapunov=_lyapunov(result, V, s, eps, q_ddot_r, q_dot_r),
                    bounds=_bounds(result, V, s, eps, q_ddot_r, q_dot_r, t0),
                    excitation=_excitation(result, q_ddot_r, q_dot_r, t0, window),
                    warnings=tuple(_warnings(sc, step, result)), result=result)



def _f(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None
