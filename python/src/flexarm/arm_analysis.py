"""The n-joint arm's analyses (plant.kind = "flexible_joint"; docs/analysis.md, "The n-joint arm in flexarm
analyze"): its linear analysis at the initial state and estimates, and the frozen loop along the run.

    >>> import flexarm
    >>> a = flexarm.analyze("two_link_planar", overrides={"sim.t_final": 0.2})   # an ArmAnalysis
    >>> [round(m["frequency"], 2) for m in a.plant_modes if m["elastic"]]        # doctest: +SKIP

Everything is read from the core's linearisation (flexarm.linearize, flexarm.linear.arm_loop_gains): the
plant's A from Pinocchio's analytic derivatives, the controller's gains by central differences. What is
reported: the linearised plant's undamped modes (springs, inertia and gravity's stiffness at the operating
point) and its damped eigenvalues; the frozen closed loop's poles, least-damped mode and transmission zeros
q_d -> q; each joint's loop-at-a-time margins (the loop broken at u_j, the other joints' loops closed); the
RK4 step limit and the frozen loop's stability and damping at ``points`` samples along the run (the trace's
state and estimates); and the checks of the integration step and sample rate against the fastest elastic mode.
"""

from __future__ import annotations

import cmath
import math
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .arm import estimate_names
from .joint_analysis import DAMPING_MARGINAL, SAMPLES_PER_ELASTIC_PERIOD, STEPS_PER_ELASTIC_PERIOD, StepStability
from .checks import Check, ChecksByName, json_ready
from .linear import linearize, margins_lines, margins_or_reason, transmission_zeros
from .numerics import rk4_amplification, rk4_step_limit
from .simulation import Result

__all__ = ["ArmAnalysis", "analyze_arm", "plant_modes"]


def plant_modes(P) -> list[dict[str, Any]]:
    """The undamped modes of a linearised arm plant P (continuous, states [q, q_dot, theta, theta_dot] per joint):
    x_pos'' = S x_pos + (velocity terms), S = A's velocity rows over its position columns, omega^2 = eig(-S).
    Sorted by omega^2; the upper n are the elastic modes (links against motors through the springs), the lower n
    the rigid-body modes, which gravity's stiffness turns into pendulum modes (omega^2 < 0: unstable open loop).
    Each: omega2 [rad²/s²], frequency [rad/s] (sqrt of omega2, nan when negative), hz, elastic (bool)."""
    A = np.asarray(P.A, dtype=float)
    n = A.shape[0] // 4
    pos = np.r_[0:n, 2 * n:3 * n]
    vel = np.r_[n:2 * n, 3 * n:4 * n]
    w2 = np.sort(np.linalg.eigvals(-A[np.ix_(vel, pos)]).real)
    w2[np.abs(w2) <= 1e-9 * max(1.0, float(np.max(np.abs(w2))))] = 0.0  # a free rigid body's zero, not a rounding's -1e-13
    return [{"omega2": float(v), "frequency": math.sqrt(v) if v >= 0 else math.nan,
             "hz": math.sqrt(v) / (2 * math.pi) if v >= 0 else math.nan, "elastic": i >= n} for i, v in enumerate(w2)]


def _s_plane(z: np.ndarray, T: float) -> np.ndarray:
    """s = log(z)/T of a discrete system's eigenvalues (the continuous-time equivalent); z = 0 (a delay) is -inf."""
    return np.array([cmath.log(v) / T if v != 0 else complex(-math.inf, 0.0) for v in z])


def _damping(s: np.ndarray) -> tuple[float, float]:
    """(natural frequency, damping ratio) of the least-damped oscillatory mode of continuous eigenvalues s,
    (nan, inf) when none oscillates."""
    osc = [v for v in s if math.isfinite(v.real) and abs(v.imag) > 1e-9 * max(1.0, abs(v))]
    if not osc:
        return math.nan, math.inf
    v = min(osc, key=lambda v: -v.real / abs(v))
    return abs(v), -v.real / abs(v)


@dataclass(frozen=True)
class ArmAnalysis(ChecksByName):
    scenario: str
    joints: tuple  #: the joints' names, in the order of every per-joint signal
    elastic_frequency: float  #: the summary's first_mode_frequency: lowest elastic mode at q0, links and motors free [rad/s]
    plant_modes: tuple  #: plant_modes() of the linearised plant at the initial state
    plant_eigenvalues: tuple  #: the continuous plant's eigenvalues there [1/s]
    loop_eigenvalues: tuple  #: the frozen closed loop's at t = 0: s [1/s], or z [-] when sampled
    loop_s: tuple  #: the same as s [1/s] (log(z)/T when sampled)
    least_damped: dict  #: the frozen loop's least-damped mode at t = 0: frequency [rad/s], damping [-]
    zeros: tuple  #: transmission zeros q_d -> q of the frozen loop at t = 0 (s, or z when sampled)
    unstable_zeros: int  #: how many (Re s > 0, or |z| > 1)
    sample_period: float  #: T [s], 0 for continuous control
    step: StepStability
    bandwidth: tuple  #: of Check
    warnings: tuple  #: (key, message)
    result: Result = field(repr=False)
    margins: dict = field(default_factory=dict)  #: linear.loop_margins: "continuous u_j" (and "sampled u_j")
    margins_reason: str = ""
    operating_point: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: complex numbers [re, im], non-finite numbers None."""

        st = self.step
        out = {"scenario": self.scenario, "kind": "flexible_joint", "joints": list(self.joints),
               "elastic_frequency": self.elastic_frequency, "plant_modes": list(self.plant_modes),
               "plant_eigenvalues": list(self.plant_eigenvalues), "loop_eigenvalues": list(self.loop_eigenvalues),
               "loop_s": list(self.loop_s), "least_damped": self.least_damped, "zeros": list(self.zeros),
               "unstable_zeros": self.unstable_zeros, "sample_period": self.sample_period,
               "operating_point": self.operating_point,
               "step": {k: getattr(st, k) for k in st.__dataclass_fields__}, "bandwidth": [c.__dict__ for c in self.bandwidth],
               "warnings": [{"key": k, "message": m} for k, m in self.warnings],
               "margins": {k: dict(m) for k, m in self.margins.items()}, "margins_reason": self.margins_reason or None}
        out["step"]["stable"] = st.stable
        return json_ready(out)

    def report(self) -> str:
        """The text report."""
        n = len(self.joints)
        T = self.sample_period
        el = [m for m in self.plant_modes if m["elastic"]]
        rigid = [m for m in self.plant_modes if not m["elastic"]]
        lines = [f"analysis of {self.scenario} (n-joint arm, {n} joints: {', '.join(self.joints)})",
                 f"lowest elastic mode at q0, links and motors free (summary): {self.elastic_frequency:.4g} rad/s", "",
                 "linearised plant at the initial state (Pinocchio's analytic derivatives; flexarm.linearize)",
                 "  elastic modes (undamped, with gravity's stiffness): " +
                 ", ".join(f"{m['frequency']:.4g} rad/s ({m['hz']:.4g} Hz)" for m in el),
                 "  rigid-body modes (gravity's stiffness): " +
                 ", ".join(f"{m['frequency']:.4g} rad/s" if m["omega2"] >= 0 else f"unstable, omega^2 = {m['omega2']:.4g}"
                           for m in rigid),
                 "  eigenvalues: " + ", ".join(_fmt_c(z) for z in self.plant_eigenvalues), "",
                 f"frozen closed loop at t = 0 (estimates frozen; {'sampled, T = ' + format(T, 'g') + ' s' if T else 'continuous'})",
                 "  poles: " + ", ".join(_fmt_c(z) for z in self.loop_eigenvalues)]
        if T:
            lines.append("  as s = log(z)/T: " + ", ".join(_fmt_c(z) for z in self.loop_s if math.isfinite(z.real)))
        ld = self.least_damped
        lines += [f"  least-damped mode: {ld['frequency']:.4g} rad/s, damping ratio {ld['damping']:.3g}",
                  f"  transmission zeros q_d -> q: {len(self.zeros)}, {self.unstable_zeros} "
                  f"{'outside the unit circle' if T else 'in the right half-plane'}" +
                  (": " + ", ".join(_fmt_c(z) for z in self.zeros) if self.zeros else ""), ""]
        st = self.step
        lines += [f"step-size stability ({st.loop}, estimates frozen, {st.points} points)",
                  f"  largest stable RK4 step: {st.dt_max:.4g} s (at t = 0: {st.dt_max_initial:.4g} s; limited by "
                  f"lambda = {_fmt_c(st.limiting_eigenvalue)} at t = {st.limiting_time:.4g} s)",
                  f"  dt = {st.dt:.4g} s: max |R(lambda dt)| = {st.amplification:.6f} -> {'stable' if st.stable else 'UNSTABLE'}",
                  f"  frozen loop along the run: max Re lambda = {st.max_real_part:.4g} 1/s, "
                  f"least damping ratio {st.min_damping:.3g}", "", "checks"]
        for c in self.bandwidth:
            lines.append(f"  [{c.verdict:8s}] {c.name}: {c.detail} (needs {c.requirement})")
            if c.change:
                lines.append(f"             change: {c.change}")
        lines += [""] + margins_lines(self.result.scenario, self.margins, self.margins_reason)
        if self.warnings:
            lines += ["", "warnings"] + [f"  {k}: {m}" for k, m in self.warnings]
        return "\n".join(lines) + "\n"

    def figures(self) -> dict[str, Any]:
        """The figures by file stem: analysis_linear (Bode, margins, poles and zeros), analysis_mimo (|q_i/u_j| of
        the plant, every pair), analysis_step (the frozen loop's eigenvalues and the RK4 region)."""
        from .linear import arm_linear_figure, mimo_figure
        from .plots import _step_figure

        sc = self.result.scenario
        P = linearize(sc, inputs=[f"u_{j + 1}" for j in range(len(self.joints))],
                      outputs=[f"q_{j + 1}" for j in range(len(self.joints))])
        return {"analysis_linear": arm_linear_figure(sc),
                "analysis_mimo": mimo_figure(P, title=f"{sc.name}: plant |q_i/u_j| at the initial state, every pair" +
                                             (f" (discrete, T = {P.dt:g} s)" if P.dt else "")),
                "analysis_step": _step_figure(self.step)}

    def plot(self, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
        """Write analysis_linear.png, analysis_mimo.png and analysis_step.png into ``out_dir``."""
        from .io import atomic_write
        from .plots import png_writer

        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        return [atomic_write(out / f"{stem}.png", png_writer(fig, 100)) for stem, fig in self.figures().items()]


def _fmt_c(z: complex) -> str:
    z = complex(z)
    if not math.isfinite(z.real):
        return str(z.real)
    return f"{z.real:.4g}" if abs(z.imag) < 1e-9 * max(1.0, abs(z)) else f"{z.real:.4g}{z.imag:+.4g}j"


def _along(result: Result, n: int, points: int) -> StepStability:
    """The frozen loop at ``points`` samples of the run (its state and estimates): the RK4 step limit (of the loop
    under continuous control, of the plant alone under sampled control, which RK4 integrates with u held), and the
    loop's stability and least damping (the discrete loop's, as s = log(z)/T, when sampled)."""
    sc = result.scenario
    cols = result.columns
    names = [f"{g}_{j + 1}" for g in ("q", "q_dot", "theta", "theta_dot") for j in range(n)] + estimate_names(n)
    idx = np.unique(np.linspace(0, len(result) - 1, max(2, points)).round().astype(int))
    continuous = (sc.with_overrides({"controller.sample_period": 0.0, "controller.delay_samples": 0})
                  if sc.sampled else sc)
    T = 0.0
    times, dtmax, maxre = [], [], []
    worst = (math.inf, 0.0, 0j)
    amp, min_damp, ev0 = 0.0, math.inf, None
    for k in idx:
        X = np.array([cols[c][k] for c in names], dtype=float)
        if not np.all(np.isfinite(X)):
            break
        t = float(result.t[k])
        L = linearize(sc, what="loop", t=t, x=X)
        T = float(L.dt or 0.0)
        if T:  # RK4 integrates the plant alone between samples; the loop's modes as s = log(z)/T
            rk = np.linalg.eigvals(np.asarray(linearize(continuous, t=t, x=X).A))
            s = _s_plane(np.linalg.eigvals(np.asarray(L.A)), T)
        else:
            rk = s = np.linalg.eigvals(np.asarray(L.A))
        if ev0 is None:
            ev0 = rk
        limits = [rk4_step_limit(z) if z.real <= 1e-12 * abs(z) else math.inf for z in rk]
        j = int(np.argmin(limits))
        if limits[j] < worst[0]:
            worst = (limits[j], t, complex(rk[j]))
        damped = rk[rk.real <= 1e-12 * np.abs(rk)]
        if len(damped):
            amp = max(amp, float(np.max(np.abs(rk4_amplification(damped * sc.sim.dt)))))
        min_damp = min(min_damp, _damping(s)[1])
        times.append(t)
        dtmax.append(min(limits))
        fin = s[np.isfinite(s.real)]
        maxre.append(float(fin.real.max()) if len(fin) else -math.inf)
    ev0 = np.zeros(0, dtype=complex) if ev0 is None else ev0
    return StepStability(
        dt=sc.sim.dt, loop="plant alone (sampled control)" if T else "closed loop (continuous control)",
        eigenvalues_initial=tuple(complex(z) for z in sorted(ev0, key=lambda z: (z.real, z.imag))),
        dt_max_initial=min([rk4_step_limit(z) for z in ev0 if z.real <= 1e-12 * abs(z)] or [math.inf]),
        dt_max=worst[0], limiting_time=worst[1], limiting_eigenvalue=worst[2], amplification=amp,
        max_real_part=max(maxre) if maxre else math.nan, min_damping=min_damp, points=len(times),
        times=np.array(times), dt_max_along=np.array(dtmax), max_real_along=np.array(maxre))


def _checks(sc, modes, step: StepStability, T: float) -> tuple:
    el = [m["frequency"] for m in modes if m["elastic"] and math.isfinite(m["frequency"])]
    w_hi = max(el) if el else math.nan
    dt = sc.sim.dt
    checks = []
    steps = 2 * math.pi / (w_hi * dt)
    ok = steps >= STEPS_PER_ELASTIC_PERIOD
    checks.append(Check("integration step resolves the fastest elastic mode", "sim.dt", steps,
                        f">= {STEPS_PER_ELASTIC_PERIOD} steps per period of the fastest elastic mode",
                        "ok" if ok else "fail", f"{steps:.4g} steps per period of {w_hi:.4g} rad/s",
                        "" if ok else f"set sim.dt <= {2 * math.pi / (STEPS_PER_ELASTIC_PERIOD * w_hi):.3g} s"))
    ok = step.stable
    checks.append(Check("integration step inside the RK4 stability region", "sim.dt", step.dt_max,
                        "|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1 for every z = lambda dt", "ok" if ok else "fail",
                        f"dt = {dt:.4g} s, largest stable {step.dt_max:.4g} s (lambda = {_fmt_c(step.limiting_eigenvalue)})",
                        "" if ok else f"set sim.dt <= {0.9 * step.dt_max:.3g} s (a 10% margin), or lower the motor-servo "
                                      "gains (arm.k_pm, arm.k_dm) that create the fast eigenvalue"))
    if T:
        per = 2 * math.pi / (w_hi * T)
        ok = per >= SAMPLES_PER_ELASTIC_PERIOD
        checks.append(Check("controller sample rate resolves the fastest elastic mode", "controller.sample_period", per,
                            f">= {SAMPLES_PER_ELASTIC_PERIOD} samples per period of the fastest elastic mode",
                            "ok" if ok else "fail", f"{per:.4g} samples per period of {w_hi:.4g} rad/s (T = {T:.4g} s)",
                            "" if ok else f"set controller.sample_period <= "
                                          f"{2 * math.pi / (SAMPLES_PER_ELASTIC_PERIOD * w_hi):.3g} s"))
    else:
        checks.append(Check("controller sample rate resolves the fastest elastic mode", "controller.sample_period", math.inf,
                            f">= {SAMPLES_PER_ELASTIC_PERIOD} samples per period of the fastest elastic mode", "n/a",
                            "continuous control (sample_period = 0)"))
    if not step.max_real_part < 0:
        v, change = "fail", ("the frozen loop is unstable: raise arm.k_dm (servo damping), lower arm.k_pm or the outer-loop "
                             "gains (controller.lambda, controller.k_s), or bound the estimates (arm.estimate_min/max)")
    elif step.min_damping < DAMPING_MARGINAL:
        v, change = "marginal", ("raise the joints' damping (arm.joint_damping) or arm.k_dm, or slow the outer loop "
                                 "(controller.lambda, adaptation.gamma_J)")
    else:
        v, change = "ok", ""
    where = "the discrete loop, as s = log(z)/T" if T else "continuous"
    checks.append(Check("frozen closed loop stable and damped along the run", "arm.k_dm", step.min_damping,
                        f"max Re lambda < 0 and least damping ratio >= {DAMPING_MARGINAL:g}", v,
                        f"max Re lambda {step.max_real_part:.4g} 1/s, least damping ratio {step.min_damping:.3g} ({where})",
                        change))
    return tuple(checks)


def analyze_arm(result: Result, points: int) -> ArmAnalysis:
    """The analyses of an arm run (every sample recorded; the arguments checked by flexarm.analysis.analyze)."""
    sc = result.scenario
    T0 = linearize(sc, what="loop")
    n = len(T0.input_labels) // 2
    q, qd = [f"q_{j + 1}" for j in range(n)], [f"q_d_{j + 1}" for j in range(n)]
    Pc = linearize(sc.with_overrides({"controller.sample_period": 0.0, "controller.delay_samples": 0}) if sc.sampled else sc)
    modes = plant_modes(Pc)
    T = float(T0.dt or 0.0)
    ev = np.linalg.eigvals(np.asarray(T0.A))
    ev = np.array(sorted(ev, key=lambda z: (z.real, z.imag)))
    s = _s_plane(ev, T) if T else ev
    w, z = _damping(s)
    Tq = linearize(sc, what="loop", inputs=qd, outputs=q)
    zeros = transmission_zeros(Tq)
    bad = int(np.sum(np.abs(zeros) > 1.0 + 1e-9)) if T else int(np.sum(zeros.real > 1e-9 * np.maximum(1.0, np.abs(zeros))))
    step = _along(result, n, points)
    checks = _checks(sc, modes, step, T)
    mg, why = margins_or_reason(sc)
    warnings = [(k, m) for k, m in result.summary.warnings]
    if not step.stable:
        warnings.append(("sim.dt", f"dt = {sc.sim.dt:g} s is outside the RK4 stability region of the linearised loop "
                                   f"(largest stable step {step.dt_max:.4g} s); the run is a numerical artefact"))
    if not step.max_real_part < 0:
        warnings.append(("controller", f"the closed loop with the estimates frozen is unstable along the run "
                                       f"(max Re lambda = {step.max_real_part:.4g} 1/s)"))
    if any(T0.operating_point["saturated"]):
        warnings.append(("actuator.max_torque", "a joint's command is saturated at the initial state: its loop is open "
                                                "in the linearisation"))
    if result.summary.status != "ok":
        warnings.append(("status", f"the run stopped: {result.summary.status} {result.summary.reason}".strip()))
    return ArmAnalysis(
        scenario=sc.name, joints=tuple(T0.operating_point["joints"]), elastic_frequency=float(result.summary.elastic_frequency),
        plant_modes=tuple(modes), plant_eigenvalues=tuple(complex(v) for v in sorted(np.linalg.eigvals(np.asarray(Pc.A)),
                                                                                      key=lambda z: (z.real, z.imag))),
        loop_eigenvalues=tuple(complex(v) for v in ev), loop_s=tuple(complex(v) for v in s),
        least_damped={"frequency": w, "damping": z}, zeros=tuple(complex(v) for v in zeros), unstable_zeros=bad,
        sample_period=T, step=step, bandwidth=checks, warnings=tuple(warnings), result=result, margins=mg,
        margins_reason=why, operating_point=dict(T0.operating_point))
