"""The flexible link's analyses (plant.kind = "flexible_link"; docs/flexible_link.md).

    >>> import flexarm
    >>> a = flexarm.analyze("spec/scenarios/core/quanser_flexible_link.toml")   # a LinkAnalysis
    >>> a.modes[0].model_hub_hz, a.modes[0].exact_hub_hz                       # doctest: +SKIP

What is checked: the modal model's frequencies against the roots of the frequency equations (the
clamped basis against the closed-form cantilever equation, the model on its hub against the exact
hub roots, of which the model's are upper bounds), the bandwidth rules that make sense for a link
(the integration step and the controller's sampling against the link's modes, the outer loop and the
command below the first mode on the hub, the frozen closed loop's stability and modal damping, the
adaptation slower than the outer loop), and the composite index J_c of lesson §8.

The modal model itself (LinkModel, link_model, the loop's matrices, the zeros) is flexarm.beam; its
names are importable from here too.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .beam import (LinkModel, _show_zero, cantilever_frequency_function, closed_loop_matrix, frozen_loop_matrix,  # noqa: F401
                   input_output, link_feedback, link_model, link_zeros, mode_shape_figure, plant_matrix,
                   transmission_zeros, zero_dynamics)
from .checks import Check, ChecksByName, json_ready
from .linear import margins_lines, margins_or_reason
from .numerics import regressor, rk4_step_limit

__all__ = ["LinkModel", "ModeCheck", "LinkAnalysis", "link_model", "cantilever_frequency_function",
           "closed_loop_matrix", "plant_matrix", "composite_index", "analyze_link", "mode_shape_figure"]

#: Separation factors and thresholds, as for the joint (flexarm.analysis).
SEPARATION_OK, SEPARATION_MARGINAL = 5.0, 2.0
STEPS_PER_PERIOD, SAMPLES_PER_PERIOD = 20, 10


@dataclass(frozen=True)
class ModeCheck:
    """Mode n of the link: the model's frequencies against the frequency equations' roots."""

    n: int
    beta_clamped: float  #: beta_n L of the clamped basis (the core's root)
    clamped_residual: float  #: |closed-form cantilever function| at that root (0 when it is a root)
    clamped_hz: float  #: its frequency with the hub held [Hz]
    model_hub_hz: float  #: the r-mode model on its hub [Hz]
    exact_hub_hz: float  #: the exact root of the hub frequency equation [Hz]
    relative_error: float  #: (model - exact) / exact, >= 0: the model is an upper bound


@dataclass(frozen=True)
class LinkAnalysis(ChecksByName):
    scenario: str
    first_frequency: float  #: first mode of the simulated model on its hub [rad/s]
    modes: tuple  #: of ModeCheck
    bandwidth: tuple  #: of Check
    eigenvalues_initial: tuple  #: the frozen closed loop at the initial estimates [1/s]
    eigenvalues_final: tuple  #: at the final estimates
    least_modal_damping: float  #: least damping ratio of the flexible closed-loop modes (both estimates)
    dt_max: float  #: largest stable RK4 step of the frozen loop (both estimates) [s]
    composite: dict  #: J_c and its terms, recomputed from the trace (trapezoid)
    warnings: tuple
    model: LinkModel = field(repr=False)
    result: Any = field(repr=False)
    zeros: dict = field(default_factory=dict)  #: transfer-function zeros of the modal model (link_zeros)
    payload: dict | None = None  #: link.payload = estimate: how well the tip mass was identified (payload_report)
    margins: dict = field(default_factory=dict)  #: linear.loop_margins (continuous control)
    margins_reason: str = ""  #: why there are no margins, else ""

    # The names the joint's Analysis has, for code that reads either.
    @property
    def elastic_frequency(self) -> float:
        return self.first_frequency

    def to_dict(self) -> dict[str, Any]:
        return json_ready({"scenario": self.scenario, "kind": "flexible_link", "first_frequency": self.first_frequency,
                           "modes": [asdict(m) for m in self.modes], "bandwidth": [asdict(c) for c in self.bandwidth],
                           "eigenvalues_initial": list(self.eigenvalues_initial),
                           "eigenvalues_final": list(self.eigenvalues_final),
                           "least_modal_damping": self.least_modal_damping, "dt_max": self.dt_max,
                           "composite": self.composite, "zeros": self.zeros, "payload": self.payload,
                           "margins": {k: dict(v) for k, v in self.margins.items()},
                           "margins_reason": self.margins_reason or None,
                           "warnings": [{"key": k, "message": m} for k, m in self.warnings]})

    def report(self) -> str:
        p = self.result.scenario.plant
        drive = (f", behind an elastic joint K = {self.model.K:g} N·m/rad, J_m = {self.model.J_m:g} kg·m²"
                 if self.model.elastic else "")
        lines = [f"analysis of {self.scenario} (flexible link, {self.model.r} clamped modes{drive})",
                 f"first mode {'of motor, joint and link' if self.model.elastic else 'on the hub'}  "
                 f"omega_1 = {self.first_frequency:.4f} rad/s ({self.first_frequency / (2 * math.pi):.4f} Hz)"]
        if self.model.elastic:
            lines.append("  frequencies of motor, joint and link (motor free): "
                         + ", ".join(f"{w / (2 * math.pi):.5g} Hz" for w in self.model.omega_drive[:8])
                         + (", ..." if len(self.model.omega_drive) > 8 else ""))
        lines += ["", "modes: the model against the roots of the frequency equations"
                  + (" (the link on its free hub, without the joint and the motor)" if self.model.elastic else ""),
                 "   n  beta_n L (clamped)  |cantilever eq.|  clamped [Hz]  model on hub [Hz]  exact on hub [Hz]  model/exact - 1"]
        for m in self.modes:
            lines.append(f"  {m.n:2d}  {m.beta_clamped:18.10f}  {m.clamped_residual:15.2e}  {m.clamped_hz:12.5f}  "
                         f"{m.model_hub_hz:17.5f}  {m.exact_hub_hz:17.5f}  {m.relative_error:15.3e}")
        extra = self.model.omega_hub[self.model.r:]
        if len(extra):
            lines.append("  exact hub modes the model omits: " + ", ".join(f"{w / (2 * math.pi):.4g} Hz" for w in extra))
        lines += ["", "bandwidth (for a link: against its modes on the hub)"]
        for c in self.bandwidth:
            lines.append(f"  [{c.verdict:8s}] {c.name}: {c.detail} (needs {c.requirement})")
            if c.change:
                lines.append(f"             change: {c.change}")
        z = self.zeros
        if z:
            lines += ["", f"zeros of the linearised modal model ({z['input']} -> output; undamped poles "
                          + ("of motor, joint and link " if self.model.elastic else "on the hub ") +
                          f"{', '.join(f'{w:.5g}' for w in z['poles'][:4])}{', ...' if len(z['poles']) > 4 else ''} rad/s)",
                      f"  hub angle ({'behind the joint spring' if z['hub_interlaced'] is None else 'collocated'}): "
                      f"{len(z['hub'])} zeros, {z['hub_nmp']} non-minimum-phase"
                      + ("" if z["hub_interlaced"] is None else
                         f", {'interlacing' if z['hub_interlaced'] else 'NOT interlacing'} with the poles") + ": "
                      + ", ".join(_show_zero(x) for x in z["hub"][:8]) + (", ..." if len(z["hub"]) > 8 else ""),
                      f"  tip position (non-collocated): {len(z['tip'])} zeros, {z['tip_nmp']} non-minimum-phase "
                      f"(Re s > 0): " + ", ".join(_show_zero(x) for x in z["tip"][:8]) + (", ..." if len(z["tip"]) > 8 else "")]
        cp = self.composite
        lines += ["", "composite index (lesson §8)  J_c = int (Q_q e^2 + eta' Q_eta eta + eta_dot' Q_d eta_dot + R u^2) dt",
                  f"  Q_q = {cp['weights']['cost_error']:g}, Q_eta = {cp['weights']['cost_modal']:g} diag(omega_i^2), "
                  f"Q_d = {cp['weights']['cost_modal_rate']:g} I, R = {cp['weights']['cost_effort']:g}",
                  f"  J_c = {cp['composite_index']:.6g}: hub error {cp['cost_error']:.4g}, modal displacement "
                  f"{cp['cost_modal']:.4g}, modal rate {cp['cost_modal_rate']:.4g}, effort {cp['cost_effort']:.4g}",
                  f"  rigid-body inertia M_qq = {self.model.M_qq:.6g} kg·m² (J_hat ends at {self.result.summary.J_hat_final:.6g}), "
                  f"hub damping {p.hub_damping:g} (b_hat ends at {self.result.summary.b_hat_final:.6g})"]
        pl = self.payload
        if pl:
            settle = "never" if pl["settling_time"] is None else f"{pl['settling_time']:.4g} s"
            lines += ["", "payload (link.payload = estimate: the tip mass from J_hat = J_0 + L^2 m_hat)",
                      f"  true {pl['true'] * 1e3:.4g} g, estimate at the end {pl['final'] * 1e3:.4g} g "
                      f"(error {pl['error'] * 1e3:+.4g} g), mean over the last quarter {pl['mean_last_quarter'] * 1e3:.4g} g "
                      f"(spread {pl['spread_last_quarter'] * 1e3:.3g} g)",
                      f"  within {pl['band'] * 1e3:.3g} g of the truth for good from t = {settle}; "
                      f"excitation int (L^2 q_r'')^2 dt = {pl['excitation']:.4g} m^4/s^3"
                      + ("; the estimate sits on a bound of link.payload_bounds" if pl["on_bound"] else "")]
        lines += [""] + margins_lines(self.result.scenario, self.margins, self.margins_reason)
        if self.warnings:
            lines += ["", "warnings"] + [f"  {k}: {m}" for k, m in self.warnings]
        return "\n".join(lines) + "\n"

    def plot(self, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
        """Write analysis_mode_shapes.png and analysis_modal_energy.png into ``out_dir``."""
        from .io import atomic_write

        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        figs = {"analysis_mode_shapes": mode_shape_figure(self.model), "analysis_modal_energy": _energy_figure(self)}
        from .plots import png_writer

        return [atomic_write(out / f"{k}.png", png_writer(f, 100)) for k, f in figs.items()]


# --------------------------------------------------------------------------------------------
# The composite index
# --------------------------------------------------------------------------------------------

def composite_index(result, m: LinkModel | None = None) -> dict[str, Any]:
    """J_c and its four terms from a run's trace by the trapezoid rule (docs/flexible_link.md)."""
    sc = result.scenario
    m = m or link_model(sc, exact_modes=1, points=2)
    w = sc.link
    t = result.t
    u = result.columns["applied_torque"] if "applied_torque" in result.columns else result.motor_torque
    trap = getattr(np, "trapezoid", None) or np.trapz
    terms = {"cost_error": w.cost_error * float(trap(result.error**2, t)),
             "cost_modal": w.cost_modal * sum(float(m.omega_clamped[i] ** 2 * trap(result.columns[f"eta_{i + 1}"] ** 2, t))
                                              for i in range(m.r)),
             "cost_modal_rate": w.cost_modal_rate * sum(float(trap(result.columns[f"eta_dot_{i + 1}"] ** 2, t))
                                                        for i in range(m.r)),
             "cost_effort": w.cost_effort * float(trap(u**2, t))}
    return {"composite_index": sum(terms.values()), **terms,
            "weights": {k: getattr(w, k) for k in ("cost_error", "cost_modal", "cost_modal_rate", "cost_effort")}}


# --------------------------------------------------------------------------------------------
# The analysis
# --------------------------------------------------------------------------------------------

def payload_report(result, band: float | None = None) -> dict[str, Any] | None:
    """How well a run with link.payload = estimate identified the tip mass (None for other runs): the final
    estimate and its error, the mean and spread (max - min) over the last quarter of the run, the time from
    which the estimate stays within ``band`` of the truth (default: 5 % of the true mass, at least 1 g), the
    excitation of the tip-mass law's regressor, int (L^2 q_r'')^2 dt, and whether it ends on a bound."""
    sc = result.scenario
    if sc.link.payload != "estimate" or "tip_mass_hat" not in result.columns:
        return None
    m_hat = np.asarray(result.columns["tip_mass_hat"])
    t = np.asarray(result.t)
    true = float(sc.plant.tip_mass)
    band = float(band if band is not None else max(0.05 * true, 1e-3))
    outside = np.nonzero(np.abs(m_hat - true) > band)[0]
    settle = 0.0 if len(outside) == 0 else (None if outside[-1] == len(t) - 1 else float(t[outside[-1] + 1]))
    last = t >= t[0] + 0.75 * (t[-1] - t[0])
    q_ddot_r, _, _ = regressor(result)
    L2 = sc.plant.beam_length**2
    trap = getattr(np, "trapezoid", None) or np.trapz
    lo, hi = sc.link.payload_bounds
    final = float(m_hat[-1])
    return {"true": true, "final": final, "error": final - true, "mean_last_quarter": float(np.mean(m_hat[last])),
            "spread_last_quarter": float(np.ptp(m_hat[last])), "band": band, "settling_time": settle,
            "excitation": float(trap((L2 * q_ddot_r) ** 2, t)),
            "on_bound": bool(min(abs(final - lo), abs(final - hi)) <= 1e-12 * max(1.0, abs(hi)))}


def _grade(x: float) -> str:
    if not math.isfinite(x):
        return "fail"
    return "ok" if x >= SEPARATION_OK else ("marginal" if x >= SEPARATION_MARGINAL else "fail")


def _damping(eigs: np.ndarray) -> float:
    osc = [z for z in eigs if abs(z.imag) > 1e-9 * max(1.0, abs(z))]
    return min((-z.real / abs(z) for z in osc), default=math.inf)


def analyze_link(result) -> LinkAnalysis:
    """Analyse a flexible-link run (every sample recorded)."""
    sc = result.scenario
    p, c, g = sc.plant, sc.controller, sc.adaptation
    lam = c.lambda_
    m = link_model(sc)
    r = m.r
    modes = []
    mu, j = p.tip_mass / p.beam_mass, p.tip_inertia / (p.beam_mass * p.beam_length**2)
    for i in range(r):
        w_exact = m.omega_hub[i]
        modes.append(ModeCheck(n=i + 1, beta_clamped=float(m.beta_clamped[i]),
                               clamped_residual=float(abs(cantilever_frequency_function(m.beta_clamped[i], mu, j))),
                               clamped_hz=float(m.omega_clamped[i] / (2 * math.pi)),
                               model_hub_hz=float(m.omega_model_hub[i] / (2 * math.pi)),
                               exact_hub_hz=float(w_exact / (2 * math.pi)),
                               relative_error=float(m.omega_model_hub[i] / w_exact - 1.0)))
    w1, w_max = m.first_frequency, m.highest_frequency
    s = result.summary
    # The frozen loop as it runs: on the measured angle (link.measurement), through the notch when it is on.
    notch = None
    if sc.link.notch != "none":
        notch = (sc.link.notch_frequency or float(link_model(sc.with_overrides({"plant.modes": sc.link.design_modes or r}),
                                                             exact_modes=1, points=2).first_frequency),
                 sc.link.notch_zero_damping, sc.link.notch_pole_damping)
    A0 = frozen_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement, notch)
    A1 = frozen_loop_matrix(m, sc, s.J_hat_final, s.b_hat_final, sc.link.measurement, notch)
    e0, e1 = np.linalg.eigvals(A0), np.linalg.eigvals(A1)
    if sc.sampled:  # RK4 integrates the plant alone between samples
        ep = np.linalg.eigvals(plant_matrix(m, sc))
        dt_max = min((rk4_step_limit(z) for z in ep), default=math.inf)
        loop = "plant alone (sampled control)"
    else:
        dt_max = min(rk4_step_limit(z) for z in np.concatenate([e0, e1]))
        loop = "frozen closed loop"
    checks = []
    dt = sc.sim.dt
    spp = 2 * math.pi / (w_max * dt)
    checks.append(Check("integration step resolves the highest simulated mode", "sim.dt", spp,
                        f">= {STEPS_PER_PERIOD} steps per period of omega_max", "ok" if spp >= STEPS_PER_PERIOD else "fail",
                        f"{spp:.4g} steps per period of omega_max = {w_max:.4g} rad/s "
                        + (f"(the highest of motor, joint and {r} modes)" if m.elastic else f"(mode {r} on the hub)"),
                        "" if spp >= STEPS_PER_PERIOD else f"sim.dt <= {2 * math.pi / (STEPS_PER_PERIOD * w_max):.3g} s"))
    if dt_max > 0:
        checks.append(Check("integration step inside the RK4 stability region", "sim.dt", dt_max / dt,
                            "dt <= the largest stable RK4 step", "ok" if dt <= dt_max else "fail",
                            f"dt = {dt:g} s, largest stable {dt_max:.4g} s ({loop})",
                            "" if dt <= dt_max else f"sim.dt <= {dt_max:.3g} s"))
    else:  # an unstable loop has no stable RK4 step: the stability check below says so
        checks.append(Check("integration step inside the RK4 stability region", "sim.dt", math.nan,
                            "dt <= the largest stable RK4 step", "n/a", f"the {loop} is itself unstable"))
    if sc.sampled:
        T = c.sample_period
        n_s = 2 * math.pi / (w1 * T)
        v = "ok" if n_s >= SAMPLES_PER_PERIOD else "fail"
        checks.append(Check("controller sample rate resolves the first mode", "controller.sample_period", n_s,
                            f">= {SAMPLES_PER_PERIOD} samples per period of omega_1", v,
                            f"{n_s:.4g} samples per period of omega_1 = {w1:.4g} rad/s",
                            "" if v == "ok" else f"controller.sample_period <= {2 * math.pi / (SAMPLES_PER_PERIOD * w1):.3g} s"))
    else:
        checks.append(Check("controller sample rate resolves the first mode", "controller.sample_period", math.nan,
                            f">= {SAMPLES_PER_PERIOD} samples per period of omega_1", "n/a",
                            "continuous control (sample_period = 0)"))
    w_outer = max(lam, (c.k_s + p.hub_damping) / m.M_qq)
    ratio = w1 / w_outer
    v = _grade(ratio)
    checks.append(Check("outer loop slower than the first mode on the hub", "controller.lambda", ratio,
                        f"omega_1 / max(lambda, (k_s + b_h)/M_qq) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)", v,
                        f"outer-loop rate {w_outer:.4g} rad/s (lambda {lam:g}, (k_s + b_h)/M_qq "
                        f"{(c.k_s + p.hub_damping) / m.M_qq:.4g}) against omega_1 {w1:.4g} rad/s: ratio {ratio:.3g}",
                        "" if v == "ok" else f"lower controller.lambda and k_s to <= {w1 / SEPARATION_OK:.3g} rad/s of bandwidth"))
    w_cmd = max((f for a, f in zip(sc.reference.amplitudes, sc.reference.frequencies) if a != 0), default=0.0)
    ratio_c = w1 / w_cmd if w_cmd > 0 else math.inf
    v = _grade(ratio_c)
    checks.append(Check("command spectrum below the first mode", "reference.frequencies", ratio_c,
                        f"omega_1 / (highest reference frequency) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)", v,
                        f"highest reference frequency {w_cmd:.4g} rad/s against omega_1 {w1:.4g} rad/s: ratio {ratio_c:.3g}",
                        "" if v == "ok" else "slow the reference or shape the command"))
    max_re = float(max(e0.real.max(), e1.real.max()))
    zmin = min(_damping(e0), _damping(e1))
    stable = max_re < 0
    checks.append(Check("frozen closed loop stable", "controller", max_re, "max Re lambda < 0 at the initial and final estimates",
                        "ok" if stable else "fail",
                        f"max Re lambda {max_re:.4g} 1/s; least damping ratio of a flexible mode {zmin:.3g} "
                        f"(structural zeta = {p.modal_damping:g}); feedback of the {sc.link.measurement} angle"
                        + ("" if sc.link.strain_gain == 0 else f", strain feedback k_eps = {sc.link.strain_gain:g}")
                        + ("" if notch is None else f", notch at {notch[0]:.4g} rad/s"),
                        "" if stable else ("feed back the hub angle (link.measurement = hub): the tip's transfer function has "
                                           "non-minimum-phase zeros" if sc.link.measurement == "tip" else "lower the gains")))
    q_ddot_r, q_dot_r, _ = regressor(result)
    gphi = g.gamma_J * q_ddot_r**2 + g.gamma_b * q_dot_r**2
    finite = np.isfinite(gphi)
    w_a = math.sqrt(float(gphi[finite].max()) / m.M_qq) if finite.any() else math.nan
    w_s = (c.k_s + p.hub_damping) / m.M_qq
    ratio_a = w_s / w_a if w_a > 0 else math.inf
    v = _grade(ratio_a)
    checks.append(Check("adaptation slower than the outer loop", "adaptation.gamma_J", ratio_a,
                        f"(k_s + b_h)/M_qq / sqrt(max phi' Gamma phi / M_qq) >= {SEPARATION_OK:g} ({SEPARATION_MARGINAL:g}: marginal)",
                        v, f"adaptation rate {w_a:.4g} rad/s (peak over the run) against (k_s + b_h)/M_qq = {w_s:.4g} rad/s: "
                           f"ratio {ratio_a:.3g}",
                        "" if v == "ok" else f"scale adaptation.gamma_J and gamma_b by <= {(ratio_a / SEPARATION_OK) ** 2:.3g}"))
    warnings = []
    if not (g.J_bounds[0] <= m.M_qq <= g.J_bounds[1]):
        warnings.append(("adaptation.J_bounds", f"[{g.J_bounds[0]:g}, {g.J_bounds[1]:g}] excludes the rigid-body inertia "
                                                f"M_qq = {m.M_qq:.4g} the estimate J_hat stands for"))
    for k, msg in s.warnings:
        warnings.append((k, msg))
    if s.status != "ok":
        warnings.append(("status", f"the run stopped: {s.status} {s.reason}".strip()))
    mg, why = margins_or_reason(sc)
    return LinkAnalysis(margins=mg, margins_reason=why, scenario=sc.name, first_frequency=w1, modes=tuple(modes), bandwidth=tuple(checks),
                        eigenvalues_initial=tuple(complex(z) for z in e0), eigenvalues_final=tuple(complex(z) for z in e1),
                        least_modal_damping=zmin, dt_max=dt_max, composite=composite_index(result, m),
                        warnings=tuple(warnings), model=m, result=result, zeros=link_zeros(m, sc),
                        payload=payload_report(result))


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------

def _energy_figure(a: LinkAnalysis):
    from matplotlib.figure import Figure

    r, m = a.result, a.model
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(r.t, r.tip_deflection * 1e3, lw=0.8)
    ax1.set_ylabel("tip deflection w(L) [mm]")
    ax1.set_title("Tip deflection")
    for i in range(m.r):
        e = 0.5 * (r.columns[f"eta_dot_{i + 1}"] ** 2 + m.omega_clamped[i] ** 2 * r.columns[f"eta_{i + 1}"] ** 2)
        ax2.semilogy(r.t, np.maximum(e, 1e-30), lw=0.8, label=f"mode {i + 1}")
    ax2.set_ylabel("modal energy [J]")
    ax2.set_title("Energy of each clamped mode, (eta_dot^2 + omega^2 eta^2)/2")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.4)
    ax2.legend(loc="best", fontsize="small")
    return fig
