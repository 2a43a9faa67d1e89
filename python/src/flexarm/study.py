"""Parameter studies of the lesson's experiments (section 15, Problems 4 and 6); docs/analysis.md.

    >>> import flexarm.study as fs
    >>> st = fs.study("stiffness")             # runs, then st.rows, st.finding, st.facts
    >>> st.write("out/stiffness")              # stiffness.csv, stiffness.png, finding.txt, study.json

Each study writes a table (CSV), plots and a one-line finding. The finding is composed from the
table's own numbers (``st.facts`` holds each number it quotes), not from what the lesson predicts.

- ``adaptation_gain``: γ_J and γ_b scaled together over four decades on the benchmark.
- ``stiffness``: K = 40 → 10 with the benchmark's gains (Problem 6).
- ``motor_inertia``: the motor made heavier, J_m = 0.05 → 0.4 (section 15).
- ``excitation``: constant reference, two sines, four sines (``rich_excitation``), four slow sines,
  over a long horizon (Problem 4).
- ``spillover``: the flexible link (the Quanser loop unless the base is a link) designed on one mode,
  simulated on five; a step and a smooth command, unshaped, ZV- and ZVD-shaped, notched on the hub
  torque or low-passed, and the hub held under encoder noise with and without the notch (Problem 5).
- ``bandwidth``: one gain (``key``, default ``controller.lambda``) scaled 0.25 to 8 times on the frozen loop:
  the closed loop's bandwidth (-3 dB of q/q_d), the loop gain's margins, and the separation
  omega_e / bandwidth against the rule's omega_e / max(lambda, (k_s + b_l)/J_l); linear models only, no run.

Command line: ``flexarm study NAME [--out DIR] [--t-final S] [--gain KEY] [--set KEY=VALUE ...]``.
"""

from __future__ import annotations

import argparse
import csv
import io as _io
import json
import math
import pathlib
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import linear
from .analysis import SEPARATION_MARGINAL, SEPARATION_OK, analyze, closed_loop_jacobian, elastic_frequency, gram_closed_form
from .beam import frozen_loop_matrix, link_model
from .scenario import Scenario, ScenarioError, load_scenario, parse_override
from .simulation import simulate

__all__ = ["Study", "STUDIES", "study", "main"]


@dataclass
class Study:
    name: str
    description: str
    columns: tuple
    rows: list  #: of dicts, one per run, keyed by column
    finding: str  #: one line, from the numbers
    facts: dict  #: every number the finding quotes, by name
    series: dict = field(default_factory=dict, repr=False)  #: time series for the plots

    def column(self, name: str) -> np.ndarray:
        return np.array([r[name] for r in self.rows], dtype=float if name not in ("status", "signal", "verdict_outer",
                                                                                  "verdict_loop", "command", "shaper", "stable")
                        else object)

    def csv_text(self) -> str:
        buf = _io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow([_cell(r[c]) for c in self.columns])
        return buf.getvalue()

    def to_dict(self) -> dict[str, Any]:
        def clean(v):
            if isinstance(v, (float, np.floating)):
                return float(v) if math.isfinite(v) else None
            if isinstance(v, (np.integer,)):
                return int(v)
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            return v

        out = {"study": self.name, "description": self.description, "finding": self.finding,
               "facts": self.facts, "columns": list(self.columns), "rows": self.rows}
        if "units" in self.series:
            out["units"] = {c: self.series["units"][c] for c in self.columns}
        return clean(out)

    def write(self, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
        """Write NAME.csv, NAME.png, finding.txt and study.json into ``out_dir``."""
        from .io import atomic_write, atomic_write_text

        out = pathlib.Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [atomic_write_text(out / f"{self.name}.csv", self.csv_text()),
                 atomic_write_text(out / "finding.txt", self.finding + "\n"),
                 atomic_write_text(out / "study.json", json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n")]
        fig = _figure(self)
        from .plots import png_writer

        paths.append(atomic_write(out / f"{self.name}.png", png_writer(fig, 100)))
        return paths


def _cell(v) -> str:
    if isinstance(v, (float, np.floating)):
        return repr(float(v)) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    return str(v)


def _rms(x: np.ndarray) -> float:
    """RMS of a signal; a diverged run's overflows to inf, which is its value (no warning)."""
    if not len(x):
        return math.nan
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def _run_row(sc: Scenario, t0: float = 2.0, points: int = 21) -> tuple[dict, Any]:
    """The figures every study tabulates for one run."""
    a = analyze(sc, t0=min(t0, 0.5 * sc.sim.t_final), points=points)
    r, s = a.result, a.result.summary
    late = r.t >= t0
    eps = a.torque_error
    bound = ((r.J_hat <= sc.adaptation.J_bounds[0]) | (r.J_hat >= sc.adaptation.J_bounds[1])
             | (r.b_hat <= sc.adaptation.b_bounds[0]) | (r.b_hat >= sc.adaptation.b_bounds[1]))
    row = {
        "status": s.status, "omega_e": a.elastic_frequency, "rms_error": s.rms_error,
        "rms_error_late": _rms(r.error[late]), "max_abs_error": s.max_abs_error,
        "eps_tau_rms": _rms(eps), "eps_tau_rms_late": _rms(eps[late]), "peak_deflection": s.peak_deflection,
        "J_hat_final": s.J_hat_final, "b_hat_final": s.b_hat_final, "J_hat_max": float(np.max(r.J_hat)),
        "on_bound_fraction": float(np.mean(bound)),
        "frozen_max_real": a.step.max_real_part, "frozen_min_damping": a.step.min_damping,
        "dt_max": a.step.dt_max,
        "verdict_outer": a.check("outer loop slower than the elastic mode").verdict,
        "outer_ratio": a.check("outer loop slower than the elastic mode").value,
        "verdict_loop": a.check("frozen closed loop stable and damped along the run").verdict,
        "adaptation_ratio": a.check("adaptation slower than the outer loop").value,
    }
    return row, a


def _num(x: float, d: int = 3) -> str:
    return f"{x:.{d}g}"


# --------------------------------------------------------------------------------------------
# adaptation gain
# --------------------------------------------------------------------------------------------

GAIN_FACTORS = (0.1, 0.3, 1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 100, 300, 1000, 2000, 3000)


def _adaptation_gain(base: Scenario, factors: Sequence[float] = GAIN_FACTORS, **_) -> Study:
    g = base.adaptation
    rows, series = [], {}
    for f in factors:
        sc = base.with_overrides({"adaptation.gamma_J": g.gamma_J * f, "adaptation.gamma_b": g.gamma_b * f})
        row, a = _run_row(sc)
        rows.append({"factor": float(f), "gamma_J": g.gamma_J * f, "gamma_b": g.gamma_b * f, **row})
        series[f] = (a.result.t, a.result.J_hat, a.result.error)
    fac = np.array([r["factor"] for r in rows])
    rms = np.array([r["rms_error"] for r in rows])
    eps = np.array([r["eps_tau_rms"] for r in rows])
    late = np.array([r["rms_error_late"] for r in rows])
    bnd = np.array([r["on_bound_fraction"] for r in rows])
    i1 = int(np.argmin(np.abs(fac - 1.0)))
    # where larger gains stop helping: the first factor whose RMS error the next larger one does not beat
    stop = next((i for i in range(len(rms) - 1) if not rms[i + 1] < rms[i]), len(rms) - 1)
    facts = {"factor_best": fac[stop], "rms_nominal": rms[i1], "rms_best": rms[stop]}
    parts = [f"Larger adaptation gains lower the RMS tracking error up to x{fac[stop]:g} "
             f"({rms[i1]:.5f} -> {rms[stop]:.5f} rad from x1)"]
    after = slice(stop + 1, len(rms))
    unbound = [i for i in range(stop + 1, len(rms)) if bnd[i] == 0.0]
    if unbound:
        worst = max(unbound, key=lambda i: rms[i])
        facts.update(factor_worse=fac[worst], rms_worse=rms[worst], J_hat_max_worse=rows[worst]["J_hat_max"])
        parts.append(f"beyond it the error rises to {rms[worst]:.5f} rad at x{fac[worst]:g} as J_hat overshoots to "
                     f"{rows[worst]['J_hat_max']:.3g} (true {base.plant.link_inertia:g})")
    monotone = bool(np.all(np.diff(eps) > 0))
    facts.update(eps_rms_first=eps[0], eps_rms_last=eps[-1], eps_monotone=monotone)
    parts.append(f"the torque error eps_tau RMS {'grows with every step' if monotone else 'changes'} from "
                 f"{eps[0]:.3g} to {eps[-1]:.3g} N.m over the sweep and the peak deflection from "
                 f"{rows[0]['peak_deflection']:.3g} to {rows[-1]['peak_deflection']:.3g} rad")
    first_bound = next((i for i in range(len(bnd)) if bnd[i] > 0), None)
    if first_bound is not None:
        facts["factor_on_bounds"] = fac[first_bound]
        j = first_bound + int(np.argmin(rms[first_bound:]))
        if rms[j] < rms[stop]:
            facts.update(factor_dip=fac[j], rms_dip=rms[j], bound_fraction_dip=bnd[j])
            parts.append(f"from x{fac[first_bound]:g} the estimates ride the projection bounds and the error dips "
                         f"again ({rms[j]:.5f} rad at x{fac[j]:g}, bounds active {100 * bnd[j]:.0f}% of the time, "
                         f"eps_tau RMS {eps[j] / eps[i1]:.2g}x nominal)")
        else:
            parts.append(f"from x{fac[first_bound]:g} the estimates ride the projection bounds")
    bad = next((i for i in range(stop + 1, len(late)) if late[i] > late[i1] or rows[i]["status"] != "ok"), None)
    if bad is not None:
        facts.update(factor_degraded=fac[bad], rms_late_degraded=late[bad], rms_late_nominal=late[i1])
        parts.append(f"at x{fac[bad]:g} tracking after the transient is worse than at x1 (RMS after 2 s "
                     f"{late[bad]:.5f} vs {late[i1]:.5f} rad)")
    del after
    cols = ("factor", "gamma_J", "gamma_b", "status", "rms_error", "rms_error_late", "max_abs_error", "eps_tau_rms",
            "peak_deflection", "J_hat_max", "J_hat_final", "b_hat_final", "on_bound_fraction", "adaptation_ratio",
            "frozen_max_real", "dt_max")
    return Study("adaptation_gain", "gamma_J, gamma_b scaled together on the benchmark", cols, rows,
                 "; ".join(parts) + ".", facts, {"x": "factor", "time": series})


# --------------------------------------------------------------------------------------------
# stiffness, motor inertia
# --------------------------------------------------------------------------------------------

def _trend(a: float, b: float) -> str:
    if not (math.isfinite(a) and math.isfinite(b)):
        return "becomes non-finite"
    if a == 0:
        return "changes"
    r = b / a
    if abs(r - 1) < 0.02:
        return f"stays at {a:.3g} -> {b:.3g}"
    return f"{'grows' if r > 1 else 'falls'} {a:.3g} -> {b:.3g} ({r:.2g}x)"


def _stiffness(base: Scenario, values: Sequence[float] = (40.0, 30.0, 20.0, 15.0, 10.0), **_) -> Study:
    rows, series = [], {}
    for K in values:
        row, a = _run_row(base.with_overrides({"plant.stiffness": float(K)}))
        rows.append({"stiffness": float(K), **row})
        series[K] = (a.result.t, a.result.deflection, a.result.error)
    f, l = rows[0], rows[-1]
    facts = {k: (f[k], l[k]) for k in ("omega_e", "peak_deflection", "rms_error", "eps_tau_rms", "verdict_outer")}
    finding = (f"K {f['stiffness']:g} -> {l['stiffness']:g} with the same gains: omega_e {_trend(f['omega_e'], l['omega_e'])} "
               f"rad/s; peak deflection {_trend(f['peak_deflection'], l['peak_deflection'])} rad; RMS tracking error "
               f"{_trend(f['rms_error'], l['rms_error'])} rad; eps_tau RMS {_trend(f['eps_tau_rms'], l['eps_tau_rms'])} "
               f"N.m; the outer-loop separation verdict goes {f['verdict_outer']} -> {l['verdict_outer']} "
               f"(omega_e / outer-loop rate {f['outer_ratio']:.2g} -> {l['outer_ratio']:.2g}); every run "
               f"{'stays stable' if all(r['status'] == 'ok' for r in rows) else 'does not stay stable'}.")
    cols = ("stiffness", "omega_e", "status", "rms_error", "rms_error_late", "max_abs_error", "peak_deflection",
            "eps_tau_rms", "eps_tau_rms_late", "J_hat_final", "b_hat_final", "outer_ratio", "verdict_outer",
            "frozen_max_real", "frozen_min_damping", "verdict_loop")
    return Study("stiffness", "K lowered with the benchmark's gains (Problem 6)", cols, rows, finding, facts,
                 {"x": "stiffness", "time": series})


def _motor_inertia(base: Scenario, values: Sequence[float] = (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4), **_) -> Study:
    rows, series = [], {}
    for Jm in values:
        sc = base.with_overrides({"plant.motor_inertia": float(Jm)})
        row, a = _run_row(sc)
        x0 = list(sc.initial.state) + [sc.plant.link_inertia, sc.plant.link_damping]
        true_loop = float(np.linalg.eigvals(closed_loop_jacobian(sc, 0.0, x0)).real.max())
        rows.append({"motor_inertia": float(Jm), **row, "true_estimates_max_real": true_loop})
        series[Jm] = (a.result.t, a.result.deflection, a.result.error)
    ok = [r for r in rows if r["status"] == "ok"]
    f = rows[0]
    l = ok[-1] if ok else rows[0]
    first_bad = next((r for r in rows if r["status"] != "ok"), None)
    facts = {k: (f[k], l[k]) for k in ("omega_e", "rms_error", "eps_tau_rms", "frozen_min_damping", "peak_deflection")}
    parts = [f"J_m {f['motor_inertia']:g} -> {l['motor_inertia']:g}: omega_e {_trend(f['omega_e'], l['omega_e'])} rad/s, "
             f"RMS tracking error {_trend(f['rms_error'], l['rms_error'])} rad, eps_tau RMS "
             f"{_trend(f['eps_tau_rms'], l['eps_tau_rms'])} N.m, least damping ratio of the frozen loop "
             f"{_trend(f['frozen_min_damping'], l['frozen_min_damping'])}"]
    if first_bad is not None:
        facts["first_unstable"] = first_bad["motor_inertia"]
        facts["first_unstable_true_max_real"] = first_bad["true_estimates_max_real"]
        parts.append(f"at J_m = {first_bad['motor_inertia']:g} the run {first_bad['status']} (the loop frozen at the "
                     f"true J_l, b_l has Re lambda = {first_bad['true_estimates_max_real']:.3g} 1/s"
                     f"{', unstable even with exact estimates' if first_bad['true_estimates_max_real'] > 0 else ''})")
    finding = "; ".join(parts) + "."
    cols = ("motor_inertia", "omega_e", "status", "rms_error", "rms_error_late", "max_abs_error", "peak_deflection",
            "eps_tau_rms", "eps_tau_rms_late", "J_hat_final", "outer_ratio", "verdict_outer", "frozen_max_real",
            "frozen_min_damping", "true_estimates_max_real", "verdict_loop")
    return Study("motor_inertia", "the motor made heavier with the benchmark's gains (section 15)", cols, rows,
                 finding, facts, {"x": "motor_inertia", "time": series})


# --------------------------------------------------------------------------------------------
# excitation
# --------------------------------------------------------------------------------------------

#: name -> (amplitudes, frequencies, phases, offset)
SIGNALS = {
    "constant": ([], [], [], 0.5),
    "two sines": ([0.5, 0.2], [1.2, 0.4], [0.0, 0.0], 0.0),
    "four sines": ([0.5, 0.2, 0.15, 0.1], [1.2, 0.4, 2.5, 4.0], [0.0, 0.0, 0.5, 1.0], 0.0),
    "four slow sines": ([0.5, 0.2, 0.4, 0.3], [1.2, 0.4, 0.7, 1.9], [0.0, 0.0, 0.5, 1.0], 0.0),
}


def _excitation(base: Scenario, t_final: float = 300.0, **_) -> Study:
    rows, series = [], {}
    p = base.plant
    checkpoints = [c for c in (12.0, 60.0) if c < t_final] + [t_final]
    for name, (amp, freq, ph, off) in SIGNALS.items():
        sc = base.with_overrides({"reference.amplitudes": amp, "reference.frequencies": freq, "reference.phases": ph,
                                  "reference.offset": off, "sim.t_final": float(t_final)})
        a = analyze(sc, points=5)
        r = a.result
        late = r.t >= 2.0
        G = gram_closed_form(sc, 0.0, None)[0]
        row = {"signal": name, "frequencies": " ".join(f"{w:g}" for w in freq) or "-",
               "lambda_min_long_window": float(np.linalg.eigvalsh(G).min()),
               "lambda_min_run": a.excitation.lambda_min_run,
               "tau_fast": a.excitation.time_constants[0], "tau_slow": a.excitation.time_constants[1],
               "eps_tau_rms_late": _rms(a.torque_error[late]), "rms_error": r.summary.rms_error}
        for c in checkpoints:
            k = int(round(c / sc.sim.dt))
            row[f"J_hat_{c:g}s"] = float(r.J_hat[k])
            row[f"b_hat_{c:g}s"] = float(r.b_hat[k])
        row["J_error_final"] = abs(r.summary.J_hat_final - p.link_inertia)
        row["b_error_final"] = abs(r.summary.b_hat_final - p.link_damping)
        rows.append(row)
        stride = max(1, len(r) // 4000)
        series[name] = (r.t[::stride], r.J_hat[::stride], r.b_hat[::stride])
    by = {r["signal"]: r for r in rows}
    T = f"{t_final:g}s"
    c0, two, four, slow = by["constant"], by["two sines"], by["four sines"], by["four slow sines"]
    first = f"{checkpoints[0]:g}s"
    facts = {"lambda_min": {k: v["lambda_min_long_window"] for k, v in by.items()},
             "J_hat_final": {k: v[f"J_hat_{T}"] for k, v in by.items()},
             "b_hat_final": {k: v[f"b_hat_{T}"] for k, v in by.items()},
             "b_hat_first": {k: v[f"b_hat_{first}"] for k, v in by.items()},
             "eps_tau_rms_late": {k: v["eps_tau_rms_late"] for k, v in by.items()}}
    b_l = p.link_damping

    def toward(r):
        e0, e1 = abs(r[f"b_hat_{first}"] - b_l), abs(r[f"b_hat_{T}"] - b_l)
        return "toward" if e1 < e0 else "away from"

    finding = (
        f"Over {t_final:g} s: a constant reference gives lambda_min = {c0['lambda_min_long_window']:.3g} and the "
        f"estimates stop at J_hat {c0[f'J_hat_{T}']:.3g}, b_hat {c0[f'b_hat_{T}']:.3g} (true {p.link_inertia:g}, {b_l:g}); "
        f"two sines (lambda_min {two['lambda_min_long_window']:.3g}) bring J_hat to {two[f'J_hat_{T}']:.3g} and b_hat "
        f"{toward(two)} b_l ({two[f'b_hat_{first}']:.3g} at {first} -> {two[f'b_hat_{T}']:.3g}); four sines up to 4 rad/s "
        f"(lambda_min {four['lambda_min_long_window']:.3g}) settle J_hat sooner ({four[f'J_hat_{checkpoints[0]:g}s']:.3g} at "
        f"{first}) but move b_hat {toward(four)} b_l ({four[f'b_hat_{first}']:.3g} -> {four[f'b_hat_{T}']:.3g}) with eps_tau "
        f"RMS {four['eps_tau_rms_late'] / two['eps_tau_rms_late']:.2g}x the two-sine run; four sines below 2 rad/s "
        f"(lambda_min {slow['lambda_min_long_window']:.3g}) move b_hat {toward(slow)} b_l ({slow[f'b_hat_{first}']:.3g} -> "
        f"{slow[f'b_hat_{T}']:.3g}); {_bias_clause(rows, b_l, T)}.")
    cols = tuple(rows[0].keys())
    return Study("excitation", "constant vs two sines vs four sines vs four slow sines, long horizon (Problem 4)",
                 cols, rows, finding, facts, {"x": "signal", "estimates": series, "true": (p.link_inertia, b_l)})


def _bias_clause(rows: list, b_l: float, T: str) -> str:
    """Whether the final b_hat errors of the sine references are in the order of their eps_tau RMS."""
    sines = [r for r in rows if r["frequencies"] != "-"]
    err = [abs(r[f"b_hat_{T}"] - b_l) for r in sines]
    eps = [r["eps_tau_rms_late"] for r in sines]
    listing = ", ".join(f"{e:.3g} ({r['signal']}, eps_tau RMS {x:.3g})" for e, r, x in zip(err, sines, eps))
    ordered = list(np.argsort(err)) == list(np.argsort(eps))
    return (f"excitation makes the estimates converge, but not to the true values: |b_hat - b_l| at the end is {listing}"
            f", {'in the order of' if ordered else 'not in the order of'} the torque error that the estimates absorb")


# --------------------------------------------------------------------------------------------
# spillover (Problem 5): a design on few modes, a plant with more, a fast and a smooth command, shaped, notched or
# low-passed, and noise fed back
# --------------------------------------------------------------------------------------------

#: The Quanser Rotary Flexible Link's loop (spec/scenarios/core/quanser_flexible_link.toml; the plant's
#: link keys default to its figures), used when the study is given a base that is not a link.
LINK_BASE = {"plant.kind": "flexible_link", "controller.lambda": 6.0, "controller.k_s": 0.05,
             "adaptation.gamma_J": 0.05, "adaptation.gamma_b": 0.05, "adaptation.J_bounds": [1e-3, 2e-2],
             "adaptation.b_bounds": [0.0, 0.1], "initial.J_hat": 4e-3, "initial.b_hat": 0.01,
             "initial.state": [0.0, 0.0, 0.0, 0.0], "reference.amplitudes": [0.3, 0.1],
             "reference.frequencies": [1.2, 0.4]}
#: command name -> reference keys: a step of 0.3 rad at t = 0 (the offset against q(0) = 0), and the
#: scenario's two slow sines.
COMMANDS = {"step": {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [],
                     "reference.offset": 0.3},
            "smooth": {}}
#: the hub held at its initial angle under sampled control (2 kHz) with noisy encoders (1 mrad) and
#: filtered-difference velocities: the torque's content at the mode comes from the feedback of the noise.
NOISE = {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [], "reference.offset": 0.0,
         "controller.sample_period": 5e-4, "sensing.link_noise": 1e-3, "sensing.motor_noise": 1e-3,
         "sensing.velocity": "filtered_difference"}
SPILLOVER_SETTLE = 1.5  #: residual vibration is measured over t >= this [s]
#: the low-pass prefilter: 2nd-order Butterworth at omega_1 / 5 (the analysis' rule for a command below the mode)
LOWPASS_ORDER, LOWPASS_RATIO = 2, 5.0


def _shaping(name: str, w1: float) -> dict:
    """The [link] keys of a command shaping: none, zv, zvd (on the design model's first mode), notch (on
    the hub torque command at that mode, zeta_z = 0, zeta_p = 0.5) or lowpass."""
    if name in ("none", "zv", "zvd"):
        return {"link.shaper": name}
    if name == "notch":
        return {"link.notch": "command"}
    return {"link.prefilter_order": LOWPASS_ORDER, "link.prefilter_cutoff": w1 / LOWPASS_RATIO}


def _spillover(base: Scenario, design_modes: int = 1, plant_modes: int = 5, t_final: float = 3.0, **_) -> Study:
    if base.plant.kind != "flexible_link":
        base = base.with_overrides(LINK_BASE)
    common = {"plant.modes": plant_modes, "link.design_modes": design_modes, "sim.dt": 2.5e-4, "sim.t_final": float(t_final)}
    w1 = link_model(base.with_overrides({"plant.modes": design_modes}), exact_modes=1, points=2).omega_model_hub[0]
    rows, series = [], {}
    commands = {**COMMANDS, "noise": NOISE}
    cases = ([(c, sh, plant_modes) for c in COMMANDS for sh in ("none", "zv", "zvd", "notch", "lowpass")]
             + [("noise", sh, plant_modes) for sh in ("none", "notch")] + [("step", "none", design_modes)])
    for command, shaper, modes in cases:
        over = {**common, **commands[command], **_shaping(shaper, w1), "plant.modes": modes,
                "link.design_modes": min(design_modes, modes)}
        sc = base.with_overrides(over)
        r = simulate(sc)
        s = r.summary
        m = link_model(sc, exact_modes=1, points=2)
        late = r.t >= SPILLOVER_SETTLE
        e1 = 0.5 * (r.eta_dot_1**2 + m.omega_clamped[0] ** 2 * r.eta_1**2)
        rows.append({"command": command, "shaper": shaper, "plant_modes": modes, "status": s.status,
                     "rms_error": s.rms_error, "composite_index": s.composite_index,
                     "vibration_cost": s.cost_modal + s.cost_modal_rate,
                     "peak_tip_deflection": s.peak_tip_deflection,
                     "residual_mode1_energy": float(e1[late].max()),
                     "omitted_energy_peak": s.omitted_energy_peak, "omitted_energy_mean": s.omitted_energy_mean,
                     "peak_modal_energy": float((e1 + (r.omitted_energy if "omitted_energy" in r.columns else 0)).max())})
        stride = max(1, len(r) // 3000)
        series[f"{command}, {shaper}, {modes} modes"] = (r.t[::stride], r.tip_deflection[::stride])
    by = {(x["command"], x["shaper"], x["plant_modes"]): x for x in rows}
    P = plant_modes
    step, smooth = by[("step", "none", P)], by[("smooth", "none", P)]
    zv, zvd = by[("step", "zv", P)], by[("step", "zvd", P)]
    trunc = by[("step", "none", design_modes)]
    facts = {
        "omitted_peak_step": step["omitted_energy_peak"], "omitted_peak_smooth": smooth["omitted_energy_peak"],
        "omitted_ratio_step_smooth": step["omitted_energy_peak"] / smooth["omitted_energy_peak"],
        "omitted_share_step": step["omitted_energy_peak"] / step["peak_modal_energy"],
        "peak_cut_zv": step["peak_modal_energy"] / zv["peak_modal_energy"],
        "peak_cut_zvd": step["peak_modal_energy"] / zvd["peak_modal_energy"],
        "tip_step": step["peak_tip_deflection"], "tip_zvd": zvd["peak_tip_deflection"],
        "omitted_cut_zvd": step["omitted_energy_peak"] / zvd["omitted_energy_peak"],
        "vibration_cut_zvd": step["vibration_cost"] / zvd["vibration_cost"],
        "rms_cost_zvd": zvd["rms_error"] / step["rms_error"] - 1.0,
        "Jc_change_step_zvd": zvd["composite_index"] / step["composite_index"] - 1.0,
        "Jc_change_smooth_zvd": by[("smooth", "zvd", P)]["composite_index"] / smooth["composite_index"] - 1.0,
        "residual_cut_zvd": step["residual_mode1_energy"] / zvd["residual_mode1_energy"],
        "tip_truncated": trunc["peak_tip_deflection"], "tip_full": step["peak_tip_deflection"],
    }
    notch, low = by[("step", "notch", P)], by[("step", "lowpass", P)]
    noise, noise_notch = by[("noise", "none", P)], by[("noise", "notch", P)]
    smooth_low, smooth_notch = by[("smooth", "lowpass", P)], by[("smooth", "notch", P)]
    facts.update({
        "lowpass_cutoff": w1 / LOWPASS_RATIO,
        "tip_notch": notch["peak_tip_deflection"], "tip_lowpass": low["peak_tip_deflection"],
        "residual_step": step["residual_mode1_energy"], "residual_notch": notch["residual_mode1_energy"],
        "residual_rise_notch": notch["residual_mode1_energy"] / step["residual_mode1_energy"],
        "rms_cost_notch": notch["rms_error"] / step["rms_error"] - 1.0,
        "rms_cost_lowpass": low["rms_error"] / step["rms_error"] - 1.0,
        "Jc_change_step_notch": notch["composite_index"] / step["composite_index"] - 1.0,
        "Jc_change_step_lowpass": low["composite_index"] / step["composite_index"] - 1.0,
        "Jc_change_smooth_lowpass": smooth_low["composite_index"] / smooth["composite_index"] - 1.0,
        "Jc_change_smooth_notch": smooth_notch["composite_index"] / smooth["composite_index"] - 1.0,
        "vibration_cut_lowpass": step["vibration_cost"] / low["vibration_cost"],
        "noise_vibration_cut_notch": noise["vibration_cost"] / noise_notch["vibration_cost"],
        "noise_tip": noise["peak_tip_deflection"], "noise_tip_notch": noise_notch["peak_tip_deflection"],
    })
    f = facts
    on_step = {k: by[("step", k, P)] for k in ("zv", "zvd", "notch", "lowpass")}
    least_tip = min(on_step, key=lambda k: on_step[k]["peak_tip_deflection"])
    least_Jc = min(["none", *on_step], key=lambda k: by[("step", k, P)]["composite_index"])
    facts["least_tip_step"], facts["least_Jc_step"] = least_tip, least_Jc
    # Why the notch leaves more vibration: the frozen loop (initial estimates) with and without it; the least
    # damping ratio of its poles below 2 omega_1 (the first mode's, and what the notch adds there).
    sc5 = base.with_overrides({**common, "plant.modes": P})
    m5 = link_model(sc5, exact_modes=1, points=2)
    for key, nt in (("damping_mode1_loop", None), ("damping_mode1_notch", (w1, sc5.link.notch_zero_damping,
                                                                               sc5.link.notch_pole_damping))):
        e = np.linalg.eigvals(frozen_loop_matrix(m5, sc5, sc5.initial.J_hat, sc5.initial.b_hat, notch=nt))
        facts[key] = float(min(-z.real / abs(z) for z in e if z.imag > 1e-9 and abs(z) < 2 * w1))

    def change(x, what):  # a relative change in words
        return f"{'raises' if x > 0 else 'lowers'} {what} {abs(100 * x):.0f}%"
    finding = (f"Design on {design_modes} mode(s), plant on {P}: the step puts {f['omitted_peak_step']:.3g} J at peak into "
               f"the omitted modes ({100 * f['omitted_share_step']:.2g}% of the peak modal energy), "
               f"{f['omitted_ratio_step_smooth']:.3g} times what the smooth reference puts there "
               f"({f['omitted_peak_smooth']:.3g} J); a {design_modes}-mode simulation of the step predicts a peak tip "
               f"deflection of {1e3 * f['tip_truncated']:.4g} mm against {1e3 * f['tip_full']:.4g} mm on {P} modes. "
               f"Shaping the step on the design model's first mode lowers the peak modal energy {f['peak_cut_zv']:.3g}x (ZV) "
               f"and {f['peak_cut_zvd']:.3g}x (ZVD), the peak tip deflection from {1e3 * f['tip_step']:.3g} to "
               f"{1e3 * f['tip_zvd']:.3g} mm, the omitted modes' peak energy {f['omitted_cut_zvd']:.3g}x and the "
               f"vibration part of J_c {f['vibration_cut_zvd']:.3g}x (ZVD), but its delay raises the RMS error "
               f"{100 * f['rms_cost_zvd']:+.0f}% and, with unit weights, J_c {100 * f['Jc_change_step_zvd']:+.0f}%; on the "
               f"smooth reference ZVD raises J_c {100 * f['Jc_change_smooth_zvd']:+.0f}%: shaping pays for the vibration "
               f"only when the command reaches the modes and the weights value vibration over tracking. The residual "
               f"vibration after {SPILLOVER_SETTLE:g} s falls only {f['residual_cut_zvd']:.3g}x (ZVD): the shaper is tuned "
               f"on the open-loop mode, and the loop moves it. "
               f"The notch on the hub torque at that mode lowers the step's peak tip deflection to "
               f"{1e3 * f['tip_notch']:.3g} mm, and the residual vibration of mode 1 "
               f"{'rises' if f['residual_rise_notch'] > 1 else 'falls'} {max(f['residual_rise_notch'], 1 / f['residual_rise_notch']):.3g}x: "
               f"on the command it also notches the collocated loop's own damping of the mode: the frozen loop's least "
               f"damping ratio below 2 omega_1 falls from {f['damping_mode1_loop']:.3g} to {f['damping_mode1_notch']:.3g}. "
               f"With unit weights the notch {change(f['Jc_change_step_notch'], 'J_c')} on the step and "
               f"{change(f['Jc_change_smooth_notch'], 'it')} on the smooth reference. Where it pays is against what feedback puts at the mode: with the hub held under noisy "
               f"encoders it cuts the vibration part of J_c {f['noise_vibration_cut_notch']:.3g}x and the peak tip deflection "
               f"from {1e3 * f['noise_tip']:.3g} to {1e3 * f['noise_tip_notch']:.3g} mm. The low-pass prefilter "
               f"(order {LOWPASS_ORDER}, {f['lowpass_cutoff']:.3g} rad/s) lowers the step's peak tip deflection to "
               f"{1e3 * f['tip_lowpass']:.3g} mm and the vibration part of J_c {f['vibration_cut_lowpass']:.3g}x, but "
               f"{change(f['rms_cost_lowpass'], 'the RMS error')} "
               f"and J_c {100 * f['Jc_change_step_lowpass']:+.0f}% (on the smooth reference {100 * f['Jc_change_smooth_lowpass']:+.0f}%). "
               f"Of the four, {least_tip} gives the step the least peak tip deflection, and "
               f"{'no shaping' if least_Jc == 'none' else least_Jc} the least J_c with unit weights.")
    cols = ("command", "shaper", "plant_modes", "status", "rms_error", "composite_index", "vibration_cost",
            "peak_tip_deflection",
            "residual_mode1_energy", "omitted_energy_peak", "omitted_energy_mean", "peak_modal_energy")
    return Study("spillover", f"Problem 5: design on {design_modes} mode(s), plant on {P}; step, smooth and noise-driven "
                              "runs, ZV/ZVD shaping, a notch on the hub torque, a low-pass prefilter", cols, rows, finding, facts,
                 {"tip": series})


# --------------------------------------------------------------------------------------------
# bandwidth: the separation rule against the measured closed-loop bandwidth
# --------------------------------------------------------------------------------------------

BANDWIDTH_FACTORS = (0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
#: units of the bandwidth study's columns
BANDWIDTH_UNITS = {"factor": "-", "outer_rate": "rad/s", "bandwidth": "rad/s", "gain_crossover": "rad/s",
                   "phase_margin": "deg", "gain_margin_db": "dB", "phase_crossover": "rad/s", "delay_margin": "s",
                   "omega_e": "rad/s", "omega_e_over_bandwidth": "-", "rule_ratio": "-", "verdict_outer": "",
                   "stable": ""}


def _bandwidth(base: Scenario, key: str = "controller.lambda", factors: Sequence[float] = BANDWIDTH_FACTORS,
               **_) -> Study:
    """The frozen loop (estimates at their initial values) with one gain scaled: the closed loop's bandwidth
    (-3 dB of q/q_d, linear.bandwidth), the loop gain's margins (linear.margins, broken at u), and the lesson's
    separation omega_e / bandwidth against the rule's omega_e / max(lambda, (k_s + b_l)/J_l). No simulation."""
    import dataclasses

    if key not in linear.JOINT_LOCUS_KEYS:
        raise ScenarioError("--gain", f"must be one of {', '.join(linear.JOINT_LOCUS_KEYS)} (got {key!r})")
    if base.plant.kind != "flexible_joint_1":
        raise ScenarioError("plant.kind", f"{base.plant.kind}: the bandwidth study reads the one-joint loop (flexible_joint_1)")
    f = [float(x) for x in factors]
    if not f or not all(math.isfinite(x) and x > 0 for x in f):
        raise ScenarioError("factors", f"must be positive numbers (got {list(factors)})")
    p = base.plant
    field_ = "lambda_" if key == "controller.lambda" else key.split(".")[1]
    k0 = float(getattr(base.controller, field_))
    we = elastic_frequency(p.link_inertia, p.motor_inertia, p.stiffness)
    rows, curves = [], {}
    for fk in f:  # the gain replaced in place: a positive multiple of a validated gain stays valid
        sc = dataclasses.replace(base, controller=dataclasses.replace(base.controller, **{field_: k0 * fk}))
        c = sc.controller
        T = linear.linearize(sc, what="loop", inputs=["q_d"], outputs=["q"])
        ev = np.linalg.eigvals(T.A)
        stable = bool(np.all(np.abs(ev) < 1)) if T.dt else bool(np.all(ev.real < 0))
        bw = linear.bandwidth(T) if stable else math.nan
        m = linear.margins(sc)
        w_o = max(c.lambda_, (c.k_s + p.link_damping) / p.link_inertia)
        rule = we / w_o
        verdict = "ok" if rule >= SEPARATION_OK else ("marginal" if rule >= SEPARATION_MARGINAL else "fail")
        rows.append({"factor": fk, key: k0 * fk, "outer_rate": w_o, "bandwidth": bw, "gain_crossover": m["gain_crossover"],
                     "phase_margin": m["phase_margin"], "gain_margin_db": m["gain_margin_db"],
                     "phase_crossover": m["phase_crossover"], "delay_margin": m["delay_margin"], "omega_e": we,
                     "omega_e_over_bandwidth": we / bw if bw > 0 else math.nan, "rule_ratio": rule,
                     "verdict_outer": verdict, "stable": "yes" if stable else "no"})
        w = np.logspace(-1, math.log10(math.pi / T.dt) - 1e-6, 400) if T.dt else np.logspace(-1, 3, 400)
        curves[k0 * fk] = (w, np.abs(linear.frequency_response(T, w)), bw)
    cols = ("factor", key, "outer_rate", "bandwidth", "omega_e_over_bandwidth", "rule_ratio", "verdict_outer",
            "gain_crossover", "phase_margin", "gain_margin_db", "phase_crossover", "delay_margin", "omega_e", "stable")
    units = {**BANDWIDTH_UNITS, key: linear_unit(key)}
    ok = [r for r in rows if r["stable"] == "yes"]
    facts: dict[str, Any] = {"key": key, "omega_e": we}
    i1 = min(range(len(rows)), key=lambda i: abs(math.log(rows[i]["factor"])))
    n = rows[i1]
    facts.update(value_nominal=n[key], bandwidth_nominal=n["bandwidth"], outer_rate_nominal=n["outer_rate"],
                 ratio_nominal=n["omega_e_over_bandwidth"], rule_ratio_nominal=n["rule_ratio"],
                 phase_margin_nominal=n["phase_margin"], gain_crossover_nominal=n["gain_crossover"])
    parts = [f"{key} {rows[0][key]:.3g} -> {rows[-1][key]:.3g} on {base.name} ({'discrete, T = ' + format(T.dt, 'g') + ' s' if T.dt else 'continuous'}"
             f", estimates frozen at their initial values); at {key} = {n[key]:.3g} the closed loop's bandwidth "
             f"(-3 dB of q/q_d) is {n['bandwidth']:.3g} rad/s, omega_e / bandwidth = {we:.4g} / {n['bandwidth']:.3g} = "
             f"{n['omega_e_over_bandwidth']:.3g}, while the rule's outer-loop rate max(lambda, (k_s + b_l)/J_l) = "
             f"{n['outer_rate']:.3g} rad/s gives {n['rule_ratio']:.3g} ({n['verdict_outer']}); the loop gain (broken at u) "
             f"crosses over at {n['gain_crossover']:.4g} rad/s with {n['phase_margin']:.3g} deg of phase margin"]
    if ok:
        lo, hi = ok[0], ok[-1]
        parts.append(f"over the stable values the bandwidth {_trend(lo['bandwidth'], hi['bandwidth'])} rad/s, "
                     f"omega_e / bandwidth {_trend(lo['omega_e_over_bandwidth'], hi['omega_e_over_bandwidth'])} and the "
                     f"phase margin {_trend(lo['phase_margin'], hi['phase_margin'])} deg")
        facts.update(bandwidth_first=lo["bandwidth"], bandwidth_last=hi["bandwidth"],
                     phase_margin_first=lo["phase_margin"], phase_margin_last=hi["phase_margin"])
        below = next((r for r in ok if r["omega_e_over_bandwidth"] < SEPARATION_OK), None)
        if below is not None:
            facts["first_below_5"] = below[key]
            parts.append(f"omega_e / bandwidth first falls below {SEPARATION_OK:g} at {key} = {below[key]:.3g} "
                         f"({below['omega_e_over_bandwidth']:.3g}, phase margin {below['phase_margin']:.3g} deg)")
        else:
            parts.append(f"omega_e / bandwidth stays >= {SEPARATION_OK:g} at every stable value")
    bad = next((r for r in rows if r["stable"] == "no"), None)
    if bad is not None:
        facts["first_unstable"] = bad[key]
        parts.append(f"the frozen loop is unstable at {key} = {bad[key]:.3g}")
    return Study("bandwidth", f"{key} scaled: bandwidth, margins, omega_e",
                 cols, rows, "; ".join(parts) + ".", facts, {"x": key, "curves": curves, "units": units})


def linear_unit(key: str) -> str:
    """The unit of a gain the bandwidth study sweeps."""
    return {"controller.lambda": "1/s", "controller.k_s": "N·m·s/rad", "controller.k_pm": "N·m/rad",
            "controller.k_dm": "N·m·s/rad"}[key]


STUDIES: dict[str, Callable[..., Study]] = {
    "adaptation_gain": _adaptation_gain,
    "stiffness": _stiffness,
    "motor_inertia": _motor_inertia,
    "excitation": _excitation,
    "spillover": _spillover,
    "bandwidth": _bandwidth,
}


#: A study's ``values`` or ``factors`` hold at most this many entries (each one a run or a linearisation).
MAX_STUDY_VALUES = 100
#: A study's ``factors`` lie in [1/MAX_FACTOR, MAX_FACTOR] (a gain scaled further is no longer a finite number
#: the loop can use).
MAX_FACTOR = 1e6
#: The scenario key each study's ``values`` set, and the keys its ``factors`` scale.
_VALUE_KEYS = {"stiffness": "plant.stiffness", "motor_inertia": "plant.motor_inertia"}


def _check_options(name: str, sc: Scenario, options: Mapping[str, Any]) -> None:
    """Every option of a study, before anything runs: a name the study takes; ``values``/``factors`` a
    list of 1 to :data:`MAX_STUDY_VALUES` real numbers, factors within [1/MAX_FACTOR, MAX_FACTOR], and
    each entry one that gives a valid scenario. An error names the option and the entry."""
    import inspect

    takes = [p for p in inspect.signature(STUDIES[name]).parameters.values()
             if p.kind == p.POSITIONAL_OR_KEYWORD and p.name != "base"]
    known = [p.name for p in takes]
    for k in options:
        if k not in known:
            raise ScenarioError(str(k), f"is not an option of the {name} study (it takes: {', '.join(known) or 'none'})")
    for k in ("values", "factors"):
        if k not in options:
            continue
        v = options[k]
        if isinstance(v, (str, bytes, Mapping)) or not hasattr(v, "__len__") or getattr(v, "ndim", 1) != 1:
            raise ScenarioError(k, f"must be a list of numbers (got {type(v).__name__})")
        if not 1 <= len(v) <= MAX_STUDY_VALUES:
            raise ScenarioError(k, f"must hold 1 to {MAX_STUDY_VALUES} numbers (got {len(v):,}): each one is a run")
        for i, x in enumerate(v):
            if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
                raise ScenarioError(k, f"entry {i} must be a number (got {x!r})")
            x = float(x)
            if not math.isfinite(x) or x <= 0:
                raise ScenarioError(k, f"entry {i} must be a finite number > 0 (got {x!r})")
            if k == "factors" and not 1 / MAX_FACTOR <= x <= MAX_FACTOR:
                raise ScenarioError(k, f"entry {i} must lie in [{1 / MAX_FACTOR:g}, {MAX_FACTOR:g}] (got {x!r})")
            try:
                if k == "values":
                    sc.with_overrides({_VALUE_KEYS[name]: x})
                elif name == "adaptation_gain":
                    sc.with_overrides({"adaptation.gamma_J": sc.adaptation.gamma_J * x,
                                       "adaptation.gamma_b": sc.adaptation.gamma_b * x})
            except ScenarioError as exc:
                raise ScenarioError(k, f"entry {i} ({x!r}): {exc.key}: {exc.rule}") from None


def study(name: str, *, base: Scenario | str | None = None, overrides: Mapping[str, Any] | None = None,
          out_dir: str | pathlib.Path | None = None, **options: Any) -> Study:
    """Run the study ``name`` (one of :data:`STUDIES`) on ``base`` (default: the benchmark).

    ``options`` go to the study: ``factors`` (adaptation_gain), ``values`` (stiffness, motor_inertia),
    ``t_final`` (excitation, default 300 s; spillover, default 3 s, at least 2 s); ``key`` and ``factors``
    (bandwidth: the gain scaled, one of linear.JOINT_LOCUS_KEYS, default controller.lambda, and its factors). With ``out_dir`` the table, plots and finding are written.
    """
    if name not in STUDIES:
        from .scenario import did_you_mean

        raise ScenarioError("study", f"must be one of {', '.join(STUDIES)} (got {name!r}){did_you_mean(name, list(STUDIES))}")
    sc = base if isinstance(base, Scenario) else load_scenario(base, dict(overrides or {}))
    if isinstance(base, Scenario) and overrides:
        sc = base.with_overrides(dict(overrides))
    _check_options(name, sc, options)
    if "t_final" in options:
        t = options["t_final"]
        least = 2.0 if name == "spillover" else 12.0
        if not (isinstance(t, (int, float)) and math.isfinite(t) and t >= least):
            raise ScenarioError("t_final", f"must be >= {least:g} s (got {t})")
    st = STUDIES[name](sc, **options)
    if out_dir is not None:
        st.write(out_dir)
    return st


# --------------------------------------------------------------------------------------------
# Plots
# --------------------------------------------------------------------------------------------

#: The axis label of each study's swept value, with its unit.
_X_LABELS = {"factor": r"gain factor ($\gamma_J$, $\gamma_b$ times their benchmark values) [1]",
             "stiffness": "joint stiffness K [N·m/rad]", "motor_inertia": "motor inertia $J_m$ [kg·m²]"}


def _figure(st: Study):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 8), layout="constrained")
    if st.name == "spillover":
        axes = fig.subplots(2, 1, sharex=True)
        for name, (t, w) in st.series["tip"].items():
            ax = axes[0] if name.startswith("step") else axes[1]
            ax.plot(t, 1e3 * w, lw=0.8, label=name)
        axes[0].set_title("Tip deflection, step command")
        axes[1].set_title("Tip deflection, smooth command")
        for ax in axes:
            ax.set_ylabel("w(L) [mm]")
        axes[1].set_xlabel("time [s]")
    elif st.name == "bandwidth":
        xk, units = st.series["x"], st.series["units"]
        x = st.column(xk)
        (a1, a2), (a3, a4) = fig.subplots(2, 2)
        a1.loglog(x, st.column("bandwidth"), "o-", label="closed-loop bandwidth (-3 dB of q/q_d)")
        a1.loglog(x, st.column("outer_rate"), "s--", label="rule: max(lambda, (k_s + b_l)/J_l)")
        a1.axhline(st.rows[0]["omega_e"], color="k", ls=":", label=f"omega_e = {st.rows[0]['omega_e']:.4g} rad/s")
        a1.set_ylabel("frequency [rad/s]")
        a1.set_title("Outer loop against the elastic mode")
        a2.semilogx(x, st.column("omega_e_over_bandwidth"), "o-", label="omega_e / bandwidth")
        a2.semilogx(x, st.column("rule_ratio"), "s--", label="omega_e / rule's rate")
        a2.axhline(5.0, color="tab:green", ls=":", label="5 (ok)")
        a2.axhline(2.0, color="tab:red", ls=":", label="2 (marginal)")
        a2.set_ylabel("separation ratio [-]")
        a2.set_title("Bandwidth separation")
        a3.semilogx(x, st.column("phase_margin"), "o-", label="phase margin")
        a3.set_ylabel("phase margin [deg]")
        a3.set_title("Loop gain broken at u")
        for v, (w, mag, bw) in st.series["curves"].items():
            a4.semilogx(w, 20 * np.log10(mag), lw=0.8, label=f"{xk} = {v:.3g}")
        a4.axhline(-3.0, color="0.4", ls=":", label="-3 dB")
        a4.set_ylim(-40, 15)
        a4.set_xlabel("frequency [rad/s]")
        a4.set_ylabel("|q/q_d| [dB]")
        a4.set_title("Closed loop q_d -> q")
        for ax in (a1, a2, a3):
            ax.set_xlabel(f"{xk} [{units[xk]}]")
    elif st.name == "excitation":
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        J, b = st.series["true"]
        for name, (t, Jh, bh) in st.series["estimates"].items():
            ax1.plot(t, Jh, label=name)
            ax2.plot(t, bh, label=name)
        ax1.axhline(J, color="k", ls=":", label=f"J_l = {J:g}")
        ax2.axhline(b, color="k", ls=":", label=f"b_l = {b:g}")
        ax1.set_ylabel(r"$\hat J_\ell$ [kg·m²]")
        ax2.set_ylabel(r"$\hat b_\ell$ [N·m·s/rad]")
        ax2.set_xlabel("time [s]")
        ax1.set_title("Estimates for each reference")
    else:
        xk = st.series["x"]
        x = st.column(xk)
        axes = fig.subplots(2, 2)
        for ax, (col, lab) in zip(axes.flat, (("rms_error", "RMS error [rad]"), ("eps_tau_rms", r"RMS of $\varepsilon_\tau$ [N·m]"),
                                              ("peak_deflection", "peak deflection [rad]"),
                                              ("frozen_max_real", r"max Re $\lambda$, frozen loop [1/s]"))):
            y = st.column(col)
            y = np.where(np.isfinite(y) & (np.abs(y) < 1e6), y, np.nan)
            ax.plot(x, y, "o-")
            ax.set_ylabel(lab)
            ax.set_xlabel(_X_LABELS.get(xk, xk))
            if st.name == "adaptation_gain":
                ax.set_xscale("log")
            ax.grid(True, alpha=0.4)
    for ax in fig.axes:
        ax.grid(True, alpha=0.4)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="small")
    fig.suptitle(f"study {st.name}: {st.description}")
    return fig


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def main(argv: Sequence[str] | None = None) -> int:
    ap = _Parser(prog="flexarm study", description="Run a parameter study: a table, plots and a finding.")
    ap.add_argument("name", help=f"one of: {', '.join(STUDIES)}")
    ap.add_argument("--out", type=pathlib.Path, default=None, help="folder for NAME.csv, NAME.png, finding.txt, study.json")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a key of the base scenario (the benchmark)")
    ap.add_argument("--gain", default=None, metavar="KEY",
                    help="the gain the bandwidth study scales, 0.25 to 8 times its value: controller.lambda (default), "
                         "controller.k_s, controller.k_pm or controller.k_dm")
    ap.add_argument("--t-final", dest="t_final", type=float, default=None,
                    help="horizon of the excitation study (default 300 s) or the spillover study (default 3 s) [s]")
    args = ap.parse_args(argv)
    try:
        overrides = dict(parse_override(o) for o in args.overrides)
        options = {} if args.t_final is None else {"t_final": args.t_final}
        if options and args.name not in ("excitation", "spillover"):
            raise ScenarioError("--t-final", "applies to the excitation and spillover studies only")
        if args.gain is not None:
            if args.name != "bandwidth":
                raise ScenarioError("--gain", "applies to the bandwidth study only")
            options["key"] = args.gain
        st = study(args.name, overrides=overrides, out_dir=args.out, **options)
    except ScenarioError as e:
        print(f"flexarm study: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(st.csv_text() + "\n" + st.finding + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
